# Sources of src/aam (added to mp_core or mp_native)

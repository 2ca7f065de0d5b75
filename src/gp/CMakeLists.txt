# Sources of src/gp (added to mp_core or mp_native)

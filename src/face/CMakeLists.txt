# Sources of src/face (added to mp_core or mp_native)

# Sources of src/audio (added to mp_core or mp_native)

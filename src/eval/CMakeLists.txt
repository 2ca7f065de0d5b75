# Sources of src/eval (added to mp_core or mp_native)

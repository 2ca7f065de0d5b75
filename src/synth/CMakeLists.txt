# Sources of src/synth (added to mp_core or mp_native)

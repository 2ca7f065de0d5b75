# Sources of src/gp (added to mp_core or mp_native)
target_sources(mp_core PRIVATE
  kernel.cpp
  gp_likelihood.cpp
  optimize.cpp
  dynamics.cpp
  sgplvm.cpp
  predictor.cpp
  sgplvm_inference.cpp
)

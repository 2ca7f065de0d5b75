target_sources(mp_core PRIVATE
  model.cpp
  front_end.cpp
  synthesizer.cpp
  train.cpp
)

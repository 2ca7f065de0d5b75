target_sources(mp_core PRIVATE
  model.cpp
  front_end.cpp
  frame_rates.cpp
  avatar.cpp
  synthesizer.cpp
  face.cpp
)

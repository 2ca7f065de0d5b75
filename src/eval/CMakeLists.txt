# The methods of the comparison and their scoring: portable (mp_core).
target_sources(mp_core PRIVATE
  audio_to_visual.cpp
  baselines.cpp
  evaluate.cpp
  features.cpp
  frame_rate_adapters.cpp
  metrics.cpp
  model_selection.cpp
  trajectory.cpp
  voice_puppetry.cpp
)

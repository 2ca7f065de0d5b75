target_sources(mp_core PRIVATE
  pcm.cpp
  resampler.cpp
  mfcc.cpp
  normalize.cpp
)

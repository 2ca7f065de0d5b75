# Active Appearance Model: portable model, warp and training maths (mp_core).
target_sources(mp_core PRIVATE
  shape.cpp
  delaunay.cpp
  image.cpp
  warp.cpp
  pca.cpp
  quantise.cpp
  texture_images.cpp
  model.cpp
  trainer.cpp
  fit.cpp
  retarget.cpp
  params_csv.cpp
)

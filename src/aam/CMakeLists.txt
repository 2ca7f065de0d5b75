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
  mouth_interior.cpp
  params_csv.cpp
)

# stb_image_write's JPEG encoder (compiled into image.cpp) left-shifts negative
# values: undefined before C++20, what every compiler here does with it is the
# intended arithmetic shift. UBSan's check of it is off for that file alone.
if(MOUTHPIECE_ASAN AND NOT EMSCRIPTEN)
  set_source_files_properties(image.cpp TARGET_DIRECTORY mp_core PROPERTIES COMPILE_OPTIONS -fno-sanitize=shift-base)
endif()

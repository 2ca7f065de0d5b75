# Training a model file: native only (audio files, libtorch for the encoder).
add_library(mp_train STATIC
  training_clips.cpp
  train_model.cpp
)
target_link_libraries(mp_train PUBLIC mp_learn)
target_compile_options(mp_train PRIVATE -Wall -Wextra)

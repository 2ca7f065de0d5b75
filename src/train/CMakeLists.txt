# Training a model file: native only (audio files, libtorch for the encoder,
# MPI for the SGPLVM's ranks under mpirun).
add_library(mp_train STATIC
  training_clips.cpp
  train_model.cpp
  ranked_sgplvm.cpp
  viseme_labels.cpp
)
target_link_libraries(mp_train PUBLIC mp_learn mp_distributed)
target_compile_options(mp_train PRIVATE -Wall -Wextra)

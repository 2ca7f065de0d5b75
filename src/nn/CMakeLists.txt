# Sources of src/nn: portable (mp_core), the encoder network's forward pass.
target_sources(mp_core PRIVATE
  spec.cpp
  network.cpp
  network_file.cpp
  streaming.cpp
)

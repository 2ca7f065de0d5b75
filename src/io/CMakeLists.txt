# File formats: portable (mp_core).
target_sources(mp_core PRIVATE
  crc32.cpp
  atomic_file.cpp
  container.cpp
  checked.cpp
  corpus.cpp
  landmarks_csv.cpp
)

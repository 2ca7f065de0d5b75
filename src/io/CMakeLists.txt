target_sources(mp_core PRIVATE
  crc32.cpp
  atomic_file.cpp
  container.cpp
  corpus.cpp
  landmarks_csv.cpp
  json.cpp
)
if(TARGET mp_native)
  target_sources(mp_native PRIVATE audio_file.cpp)
endif()

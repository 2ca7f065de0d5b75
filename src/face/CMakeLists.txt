# Face landmarks, corpus building and the AAM over a corpus: native only (dlib, video, threads).
target_sources(mp_native PRIVATE
  landmarks.cpp
  corpus_builder.cpp
  corpus_aam.cpp
  face_builder.cpp
)
# dlib's headers call BLAS/LAPACK directly; pkg-config gives those as bare
# .so paths, which the imported target puts before our objects as link
# options, where --as-needed drops them. As libraries they come after.
target_link_libraries(mp_native PUBLIC ${DLIB_LDFLAGS_OTHER})

# Statistics the methods build on: portable (mp_core).
target_sources(mp_core PRIVATE
  gaussian.cpp
  gmm.cpp
  hmm.cpp
  kmeans.cpp
  significance.cpp
  softmax_regression.cpp
)

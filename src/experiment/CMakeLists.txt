# The evaluation protocol run on a corpus, its results and report: native only
# (files, threads), and its own library because the neural baselines it
# compares train with libtorch (mp_learn).
add_library(mp_experiment STATIC
  protocol.cpp
  protocol_runner.cpp
  report.cpp
)
target_link_libraries(mp_experiment PUBLIC mp_learn)
target_compile_options(mp_experiment PRIVATE -Wall -Wextra)

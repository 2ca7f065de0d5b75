# The evaluation protocol run on a corpus, its results and report: native only
# (files, threads), and its own library because the methods it compares
# train with libtorch (mp_train, mp_learn).
add_library(mp_experiment STATIC
  model_method.cpp
  protocol.cpp
  protocol_runner.cpp
  report.cpp
)
target_link_libraries(mp_experiment PUBLIC mp_train)
target_compile_options(mp_experiment PRIVATE -Wall -Wextra)

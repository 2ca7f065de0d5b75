# src/learn, native only: training nn networks with libtorch, and the neural
# baselines of the evaluation. Its own library so that only what trains links
# libtorch; only torch_net.cpp and trainer.cpp include torch's headers (slow to
# compile), the public headers do not (torch_hooks.hpp excepted: it is for
# callers with torch code of their own).
find_package(Torch REQUIRED)
add_library(mp_learn STATIC
  torch_net.cpp
  trainer.cpp
  regressors.cpp
)
target_link_libraries(mp_learn PUBLIC mp_native PRIVATE torch)
target_compile_options(mp_learn PRIVATE -Wall -Wextra)

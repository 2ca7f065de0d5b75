# Benchmarks: tools that print speed figures (never timed asserts in tests).
function(mp_bench name library)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${library})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
endfunction()

mp_bench(bench_mfcc mp_native)
mp_bench(bench_gp_eval mp_core)
mp_bench(bench_stream mp_experiment)
# Native (dlib, video): faces made from strangers' clips, driven by their own voices.
mp_bench(bench_face mp_native)
# Portable (mp_core only): tools/bench/wasm builds the same source as WebAssembly.
mp_bench(bench_synth_stages mp_core)
mp_bench(bench_nn mp_core)
# Native, links libtorch (src/learn).
mp_bench(bench_learn mp_learn)
# Native, links MPI (src/distributed): the SGPLVM fit across ranks.
mp_bench(bench_gp_ranks mp_distributed)

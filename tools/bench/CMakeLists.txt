# Benchmarks: tools that print speed figures (never timed asserts in tests).
add_executable(bench_mfcc bench_mfcc.cpp)
target_link_libraries(bench_mfcc PRIVATE mp_native)
target_compile_options(bench_mfcc PRIVATE -Wall -Wextra)

add_executable(bench_gp_eval bench_gp_eval.cpp)
target_link_libraries(bench_gp_eval PRIVATE mp_core)
target_compile_options(bench_gp_eval PRIVATE -Wall -Wextra)

add_executable(bench_stream bench_stream.cpp)
target_link_libraries(bench_stream PRIVATE mp_native)
target_compile_options(bench_stream PRIVATE -Wall -Wextra)

# Portable (mp_core only): tools/bench/wasm builds the same source as WebAssembly.
add_executable(bench_synth_stages bench_synth_stages.cpp)
target_link_libraries(bench_synth_stages PRIVATE mp_core)
target_compile_options(bench_synth_stages PRIVATE -Wall -Wextra)

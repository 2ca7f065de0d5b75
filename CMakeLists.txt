cmake_minimum_required(VERSION 3.20)
project(mouthpiece VERSION 0.1.0 LANGUAGES CXX)

# One build for both targets. Natively it makes the core library, the
# `mouthpiece` command-line tool and the GoogleTest suite; under `emcmake` it
# makes the same core as an ES-module WebAssembly build with Embind bindings.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MOUTHPIECE_ASAN "Build with AddressSanitizer and UBSan (native only)" OFF)
# With clang: coverage for libFuzzer on everything, and the libFuzzer target (tools/fuzz).
option(MOUTHPIECE_LIBFUZZER "Build the libFuzzer target (clang; native only)" OFF)
# Training is dominated by dense products; with AVX2/FMA Eigen runs them about
# 3x faster. Off by default so binaries run on any x86-64 machine.
option(MOUTHPIECE_MARCH_NATIVE "Optimise the native build for this machine's CPU (-march=native)" OFF)

# Under emcmake, CMake searches only the Emscripten sysroot; the header-only
# dependencies live in Debian's /usr/include, so look there explicitly.
find_package(Eigen3 3.4 REQUIRED NO_MODULE NO_CMAKE_FIND_ROOT_PATH)
find_path(KISSFFT_INCLUDE_DIR kissfft.hh PATHS /usr/include/kissfft
          NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH REQUIRED)
find_path(STB_INCLUDE_DIR stb_image.h PATHS /usr/include/stb
          NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH REQUIRED)

if(MOUTHPIECE_ASAN AND NOT EMSCRIPTEN)
  # UBSan reports are errors (the test suite and the fuzzers fail on the first).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MOUTHPIECE_LIBFUZZER AND NOT EMSCRIPTEN)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(MOUTHPIECE_MARCH_NATIVE AND NOT EMSCRIPTEN)
  add_compile_options(-march=native)
endif()
if(EMSCRIPTEN)
  # C++ exceptions must be catchable so the bindings can turn them into JS
  # Errors (Emscripten disables catching by default); native wasm exception
  # handling costs nothing on the non-throwing path, and every object must use
  # the same scheme.
  add_compile_options(-msimd128 -fwasm-exceptions)
  add_link_options(-fwasm-exceptions)
endif()

# mp_core: portable C++ (no files, threads or OS calls) shared by native and WASM.
add_library(mp_core STATIC)
target_include_directories(mp_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(mp_core SYSTEM PUBLIC ${KISSFFT_INCLUDE_DIR} ${STB_INCLUDE_DIR})
target_link_libraries(mp_core PUBLIC Eigen3::Eigen)
target_compile_definitions(mp_core PUBLIC EIGEN_MPL2_ONLY)
if(NOT EMSCRIPTEN)
  target_compile_options(mp_core PRIVATE -Wall -Wextra)
endif()

if(NOT EMSCRIPTEN)
  # mp_native: what only the native tools need (audio/video files, dlib, threads, results files).
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
  pkg_check_modules(DLIB REQUIRED IMPORTED_TARGET dlib-1)
  find_package(Threads REQUIRED)
  # Header-only: JSON of the evaluation's results (src/experiment) and the
  # command line's parser (src/cli and its tests).
  find_package(nlohmann_json 3 REQUIRED)
  find_package(CLI11 2 CONFIG REQUIRED)
  add_library(mp_native STATIC)
  target_link_libraries(mp_native PUBLIC mp_core PkgConfig::SNDFILE PkgConfig::DLIB Threads::Threads
                        nlohmann_json::nlohmann_json)
  target_compile_options(mp_native PRIVATE -Wall -Wextra)
endif()

# Every folder of src/ is wholly portable (its sources go to mp_core) or
# wholly native (mp_native, or the command-line tool); README's layout table
# says which.
add_subdirectory(src/common)
add_subdirectory(src/io)
add_subdirectory(src/audio)
add_subdirectory(src/aam)
add_subdirectory(src/stats)
add_subdirectory(src/nn)
add_subdirectory(src/gp)
add_subdirectory(src/synth)
add_subdirectory(src/eval)

if(EMSCRIPTEN)
  add_subdirectory(src/wasm)
  add_subdirectory(tools/fuzz)  # the fuzz driver for Node (build/wasm/tools/fuzz/mp_fuzz.cjs)
else()
  add_subdirectory(src/host)
  add_subdirectory(src/media)
  add_subdirectory(src/face)
  add_subdirectory(src/learn)
  add_subdirectory(src/distributed)
  add_subdirectory(src/train)
  add_subdirectory(src/experiment)
  add_subdirectory(src/cli)
  add_subdirectory(tools/bench)
  add_subdirectory(tools/fuzz)

  enable_testing()
  add_subdirectory(tests/native)
endif()

# The WebAssembly module: Embind bindings over mp_core, built as one ES module
# (mouthpiece.mjs + mouthpiece.wasm) that runs in pages, Workers, AudioWorklets
# and, given the wasm bytes, in Node (see web/mouthpiece-core.mjs).
set(MOUTHPIECE_WEB_DIST "${PROJECT_SOURCE_DIR}/web/dist" CACHE PATH
    "Where the WebAssembly module is written (the JS package loads it from web/dist)")

add_executable(mouthpiece_wasm bindings.cpp)
target_link_libraries(mouthpiece_wasm PRIVATE mp_core)
set_target_properties(mouthpiece_wasm PROPERTIES
  OUTPUT_NAME mouthpiece
  SUFFIX .mjs
  RUNTIME_OUTPUT_DIRECTORY "${MOUTHPIECE_WEB_DIST}")
# ENVIRONMENT leaves out node on purpose: an ES6 build that includes it fails in
# Node ("__dirname is not defined"); Node instead passes the bytes as wasmBinary.
target_link_options(mouthpiece_wasm PRIVATE
  -O3
  -lembind
  -sMODULARIZE=1
  -sEXPORT_ES6=1
  -sEXPORT_NAME=createModule
  -sENVIRONMENT=web,worker
  -sALLOW_MEMORY_GROWTH=1)

#pragma once
// Where tests find the shared corpus and the committed fixtures.
#include <cstdlib>
#include <string>

namespace mp::test {

// ../shared beside the repository, or $MOUTHPIECE_SHARED.
inline std::string sharedDir() {
    if (const char* s = std::getenv("MOUTHPIECE_SHARED")) return s;
    return std::string(MP_SOURCE_DIR) + "/../shared";
}
inline std::string gridS1(const std::string& id) { return sharedDir() + "/data/grid-s1/video/" + id + ".mpg"; }
inline std::string fixture(const std::string& name) { return std::string(MP_SOURCE_DIR) + "/tests/fixtures/" + name; }
inline std::string tempPath(const std::string& name) { return std::string(MP_BINARY_DIR) + "/test-tmp-" + name; }

}  // namespace mp::test

#pragma once
// Numbers stored as container metadata text: %.17g, so doubles round-trip exactly.
#include <cstdio>
#include <string>

namespace mp::audio {

inline std::string exactNumberText(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

}  // namespace mp::audio

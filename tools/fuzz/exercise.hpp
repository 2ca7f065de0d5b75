#pragma once
// What the fuzzers do with one file: parse it, load it as a model (and as an
// AAM, and its VTLN section if it has one), and if it loads, use it as the browser and the CLI would: offline
// synthesis (both initialisations), streaming with look-ahead, the renderer's
// appearance and one CPU-rendered frame. Any std::exception is a refusal
// (its message must name the problem); a loaded file whose outputs are not
// finite is a silent NaN, the failure this counts.
#include <cstddef>
#include <cstdint>
#include <string>

namespace mp::fuzz {

struct Outcome {
    enum Kind { Refused, Loaded, RuntimeError, SilentNaN, OutOfMemory } kind = Refused;
    std::string message;  // the refusal or error, or what was not finite
};

Outcome exercise(const uint8_t* data, size_t size);
const char* kindName(Outcome::Kind k);

}  // namespace mp::fuzz

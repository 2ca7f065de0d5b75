#pragma once
// What the fuzzers do with one file: parse it, load it as a model (and as an
// AAM, and its VTLN section if it has one), and if it loads, use it as the browser and the CLI would: offline
// synthesis (both initialisations), streaming with look-ahead, the renderer's
// appearance and one CPU-rendered frame. Any std::exception is a refusal
// (its message must name the problem); a loaded file whose outputs are not
// finite is a silent NaN, the failure this counts. A face file (.mpf) is
// exercised against a model: loaded, attached (retargeted) and drawn.
#include <cstddef>
#include <cstdint>
#include <string>

namespace mp::synth {
struct Model;
}

namespace mp::fuzz {

struct Outcome {
    enum Kind { Refused, Loaded, RuntimeError, SilentNaN, OutOfMemory } kind = Refused;
    std::string message;  // the refusal or error, or what was not finite
};

Outcome exercise(const uint8_t* data, size_t size);
// The face file in `data` attached to `model` (replacing the face it draws),
// then offline synthesis and one drawn frame.
Outcome exerciseFace(const uint8_t* data, size_t size, synth::Model& model);
const char* kindName(Outcome::Kind k);

}  // namespace mp::fuzz

#pragma once
// `mouthpiece synth MODEL IN`: speech -> AAM parameters, landmarks, video.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/render_video.hpp"

namespace mp::cli {

// Refinement per frame of a stream with look-ahead by default, as in the JS package.
inline constexpr int kStreamIterations = 5;

struct SynthArgs {
    std::string model, input;
    std::string paramsCsv, landmarksCsv, video;  // what to write; at least one
    RenderOptions render;                        // with `video`: the input's audio, the side-by-side video
    std::string init = "bc";
    std::optional<int> lookahead;  // given: stream through the live synthesiser
    std::optional<int> iterations;  // unset: see refinementIterations
};

// The refinement iterations a run uses: the given ones, else 0 offline and
// kStreamIterations per frame when streaming.
inline int refinementIterations(const SynthArgs& args) {
    return args.iterations.value_or(args.lookahead ? kStreamIterations : 0);
}

void defineSynth(CLI::App& app, SynthArgs& args);
int runSynth(const SynthArgs& args);

}  // namespace mp::cli

#pragma once
// `mouthpiece synth MODEL IN`: speech -> AAM parameters, landmarks, video.
#include <string>

#include <CLI/CLI.hpp>

#include "cli/render_video.hpp"

namespace mp::cli {

struct SynthArgs {
    std::string model, input;
    std::string face;  // another person's face to draw (.mpf); empty: the model's own
    std::string paramsCsv, landmarksCsv, blendshapes, video;  // what to write; at least one
    RenderOptions render;                        // with `video`: the input's audio, the side-by-side video
    std::string init = "bc";
    bool stream = false;  // through the live synthesiser, in 10 ms chunks
    int iterations = 0;   // eq. 9 refinement (offline; 0: the encoder's output, the most accurate)
};

void defineSynth(CLI::App& app, SynthArgs& args);
int runSynth(const SynthArgs& args);

}  // namespace mp::cli

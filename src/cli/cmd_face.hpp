#pragma once
// `mouthpiece face IN -o FACE.mpf`: a face to draw from a photo or a video.
#include <string>

#include <CLI/CLI.hpp>

namespace mp::cli {

struct FaceArgs {
    std::string input, output;
};

void defineFace(CLI::App& app, FaceArgs& args);
int runFace(const FaceArgs& args);

}  // namespace mp::cli

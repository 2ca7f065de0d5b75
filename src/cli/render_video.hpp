#pragma once
// AAM parameter tracks (25 Hz) to an H.264 video: the CPU reference renderer
// draws each frame over the model's background; the sound of `audioPath` is
// muxed in and, with `sideBySidePath`, the original video's frames stand to the
// left. Used by `render` and by `synth -o`.
#include <string>

#include <Eigen/Core>

#include "aam/model.hpp"

namespace mp::cli {

struct RenderOptions {
    double fps = 25;
    std::string audioPath;       // empty: silent video
    std::string sideBySidePath;  // empty: the rendering alone
};

// Frames whose row is not finite repeat the previous face. Throws
// std::runtime_error if the parameters do not fit the model or ffmpeg fails.
void renderParamsVideo(const aam::AamModel& model, const Eigen::MatrixXf& params, const std::string& outPath,
                       const RenderOptions& options);

}  // namespace mp::cli

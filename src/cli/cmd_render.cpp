// `mouthpiece render MODEL PARAMS.csv -o OUT.mp4`: AAM parameters to video.
#include <cmath>
#include <cstdio>

#include "aam/params_csv.hpp"
#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "cli/render_video.hpp"
#include "io/atomic_file.hpp"

namespace mp::cli {

int cmdRender(int argc, char** argv) {
    Args args("render",
              "Render AAM parameters (one row per video frame) as an H.264 video of the face over the model's "
              "background, at the reference pose; frames without parameters repeat the previous face.");
    args.positional("MODEL", "an AAM file or a model file holding one under aam/");
    args.positional("PARAMS", "parameters CSV (frame,p0,p1,...)");
    args.option("output", "OUT.mp4", "video to write", std::nullopt, 'o');
    args.option("audio", "IN", "audio (or video) file whose sound is muxed in");
    args.option("side-by-side", "VIDEO", "put this video's frames to the left of the rendering");
    args.option("fps", "F", "frame rate of the parameters", "25");
    if (!args.parse(argc, argv)) return 0;
    if (!args.has("output")) throw UsageError("missing -o OUT.mp4");
    const double fps = args.getDouble("fps");
    if (!(fps > 0)) throw UsageError("--fps must be positive");
    const aam::AamModel model = aam::AamModel::load(args.get("MODEL"));
    const auto text = io::readFile(args.get("PARAMS"));
    const Eigen::MatrixXf params = aam::parseParamsCsv(std::string(text.begin(), text.end()), args.get("PARAMS"));
    RenderOptions opt;
    opt.fps = fps;
    if (args.has("audio")) opt.audioPath = args.get("audio");
    if (args.has("side-by-side")) opt.sideBySidePath = args.get("side-by-side");
    renderParamsVideo(model, params, args.get("output"), opt);
    return 0;
}

}  // namespace mp::cli

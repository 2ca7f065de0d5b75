// `mouthpiece render MODEL PARAMS.csv -o OUT.mp4`: AAM parameters to video.
#include <cmath>
#include <cstdio>

#include "aam/corpus_aam.hpp"
#include "aam/params_csv.hpp"
#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "cli/video_writer.hpp"
#include "common/progress.hpp"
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
    if (params.cols() != model.paramCount())
        throw std::runtime_error(args.get("PARAMS") + " has " + std::to_string(params.cols()) +
                                 " parameters per frame, the AAM " + std::to_string(model.paramCount()));
    std::vector<aam::Image> original;
    if (args.has("side-by-side")) original = aam::readVideoFrames(args.get("side-by-side"));

    const int width = model.frameWidth() * (original.empty() ? 1 : 2);
    VideoWriter out(args.get("output"), width, model.frameHeight(), fps, args.has("audio") ? args.get("audio") : "");
    Eigen::VectorXf c = Eigen::VectorXf::Zero(model.paramCount());
    Progress progress("render", size_t(params.rows()));
    for (Eigen::Index t = 0; t < params.rows(); ++t) {
        if (params.row(t).allFinite()) c = params.row(t).transpose();
        aam::Image face = model.render(c);
        if (!original.empty()) {
            // Past the end of the original, its last frame stays.
            const aam::Image& left = original[std::min<size_t>(size_t(t), original.size() - 1)];
            face = aam::tile({left, face}, 2);
        }
        out.write(face);
        progress.advance();
    }
    progress.finish();
    out.finish();
    std::fprintf(stderr, "%ld frames -> %s\n", long(params.rows()), args.get("output").c_str());
    return 0;
}

}  // namespace mp::cli

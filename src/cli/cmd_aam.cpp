#include "cli/cmd_aam.hpp"

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "aam/params_csv.hpp"
#include "cli/clip_list.hpp"
#include "cli/option_checks.hpp"
#include "cli/usage_error.hpp"
#include "host/parallel.hpp"
#include "host/progress.hpp"
#include "io/atomic_file.hpp"
#include "io/landmarks_csv.hpp"

namespace mp::cli {
namespace {

long fileSize(const std::string& path) {
    struct stat st {};
    return stat(path.c_str(), &st) == 0 ? long(st.st_size) : -1;
}

void writePng(const std::string& path, const aam::Image& img) {
    const auto png = aam::encodePng(img);
    io::writeFileAtomic(path, png.data(), png.size());
}

void printTracking(const char* name, const face::TrackingFigures& f) {
    std::printf("  %-10s frames %ld  landmark RMSE vs dlib %.3f px  PSNR face %.2f dB (worst %.2f)  mouth at display "
                "size %.2f dB, SSIM %.3f  jitter %.3f px  median texture residual %.1f\n",
                name, f.frames, f.landmarkRmse, f.meanPsnr, f.worstPsnr, f.mouthPsnr, f.mouthSsim, f.jitter,
                f.textureResidual);
}

void defineModelAndCorpus(CLI::App& app, std::string& model, std::string& corpus) {
    app.add_option("MODEL", model, "an AAM file or a model file holding one under aam/")->required();
    app.add_option("CORPUS", corpus, "corpus file")->required();
}

// --clips a,b,c or --LIST FILE (not both); `what` says whose ids they are: "training", "held-out".
void defineClipChoice(CLI::App& app, std::string& ids, std::string& listFile, const std::string& listOption,
                      const std::string& what) {
    CLI::Option* clips = app.add_option("--clips", ids, "comma-separated " + what + " clip ids")->type_name("IDS");
    app.add_option("--" + listOption, listFile, "file with one " + what + " clip id per line")
        ->type_name("FILE")
        ->excludes(clips);
}

// --method: where a frame's parameters come from (face::ParamSource).
void defineParamSource(CLI::App& app, std::string& method) {
    app.add_option("--method", method,
                   "fit (AAM search from the landmarks) or project (landmarks + sampled texture)")
        ->type_name("M")
        ->check(parsedBy(face::parseParamSource, "fit|project"));
}

}  // namespace

void defineAamTrain(CLI::App& app, AamTrainArgs& args) {
    app.footer("Trains an Active Appearance Model on the frames of a corpus (reads each clip's video).");
    app.add_option("CORPUS", args.corpus, "corpus file (mouthpiece corpus)")->required();
    app.add_option("-o,--output", args.output, "where to write the AAM")->type_name("AAM")->required();
    defineClipChoice(app, args.clipIds, args.listFile, "train-list", "training");  // neither: all clips
    app.add_option("--variance", args.variance, "fraction of variance kept by the shape, texture and combined PCA")
        ->type_name("F")
        ->check(fraction());
    app.add_option("--shape-variance", args.shapeVariance, "override --variance for the shape PCA")
        ->type_name("F")
        ->check(fraction());
    app.add_option("--texture-variance", args.textureVariance, "override --variance for the texture PCA")
        ->type_name("F")
        ->check(fraction());
    app.add_option("--combined-variance", args.combinedVariance, "override --variance for the combined PCA")
        ->type_name("F")
        ->check(fraction());
    app.add_option("--texture-size", args.training.aam.textureWidth, "face width in the texture frame, pixels")
        ->type_name("W")
        ->check(atLeast(1));
    app.add_option("--texture-frames", args.training.textureFrames, "frames sampled for the texture and combined PCA")
        ->type_name("N")
        ->check(atLeast(3));
    app.add_option("--basis-bits", args.training.aam.basisBits, "quantisation of the saved texture basis")
        ->type_name("B")
        ->check(CLI::IsMember({8, 16}));
}

int runAamTrain(const AamTrainArgs& args) {
    face::CorpusTrainOptions o = args.training;
    o.aam.shapeVariance = args.shapeVariance.value_or(args.variance);
    o.aam.textureVariance = args.textureVariance.value_or(args.variance);
    o.aam.combinedVariance = args.combinedVariance.value_or(args.variance);
    const io::Corpus corpus = io::loadCorpus(args.corpus);
    const auto clips = selectClips(corpus, args.listFile, args.clipIds, 0);
    std::fprintf(stderr, "training on %zu clips, %u threads\n", clips.size(), workerCount());
    const aam::AamModel model = face::trainFromCorpus(corpus, clips, o);
    model.save(args.output);
    const auto& s = model.stats();
    const auto& w = model.warp();
    std::printf("AAM: %d shape modes (%.1f%% of shape variance), %d texture modes (%.1f%%), %d combined parameters "
                "(%.1f%%)\n",
                s.shapeModes, 100 * s.shapeVariance, s.textureModes, 100 * s.textureVariance, model.paramCount(),
                100 * s.combinedVariance);
    std::printf("trained on %d shapes, %d textures; texture %dx%d (%d pixels inside the mesh), %zu triangles\n",
                s.trainingShapes, s.trainingTextures, w.width(), w.height(), w.pixelCount(), w.triangles().size());
    std::printf("wrote %s (%ld bytes)\n", args.output.c_str(), fileSize(args.output));
    return 0;
}

void defineAamInterior(CLI::App& app, AamInteriorArgs& args) {
    app.footer(
        "Gives an AAM (or the AAM of a model file) the inside of the mouth drawn from real frames "
        "(aam/mouth_interior.hpp): exemplars of the corpus's frames, chosen by the inner lips' shape, so that the "
        "teeth read as teeth. Writes the same file with the interior added or replaced.");
    defineModelAndCorpus(app, args.model, args.corpus);
    app.add_option("-o,--output", args.output, "where to write the file")->type_name("OUT")->required();
    defineClipChoice(app, args.clipIds, args.listFile, "train-list", "training");  // neither: all clips
    app.add_option("--exemplars", args.exemplars, "interiors kept")
        ->type_name("K")
        ->check(CLI::Range(2, aam::MouthInterior::kMaxExemplars));
}

int runAamInterior(const AamInteriorArgs& args) {
    io::Container file = io::Container::load(args.model);
    const aam::AamModel model = aam::AamModel::load(file);
    if (model.pointCount() != 68) throw std::runtime_error("the AAM has " + std::to_string(model.pointCount()) +
                                                           " points: a mouth interior needs dlib's 68");
    const io::Corpus corpus = io::loadCorpus(args.corpus);
    const auto ids = selectClips(corpus, args.listFile, args.clipIds, 0);
    std::vector<aam::MouthInterior::Sample> samples;
    Progress progress("interiors", ids.size());
    for (const std::string& id : ids) {
        const io::CorpusClip& clip = *corpus.find(id);
        const auto frames = face::readVideoFrames(clip.source);
        for (Eigen::Index t = 0; t < clip.frames() && t < Eigen::Index(frames.size()); ++t) {
            if (!clip.detected[t] || !clip.usable[t] || !clip.landmarks.row(t).allFinite()) continue;
            const aam::Shape lm = clip.landmarks.row(t).transpose();
            // The frame's lighting, removed as the AAM removes it from the face.
            const aam::Image& frame = frames[size_t(t)];
            samples.push_back(aam::MouthInterior::sample(frame, lm, model.project(lm, frame).light));
        }
        progress.advance();
    }
    progress.finish();
    const aam::MouthInterior interior = aam::buildMouthInterior(samples, args.exemplars);
    // Replaces an interior the file already has.
    const std::string prefix = "aam/interior/";
    std::vector<std::string> arrays, meta;
    for (const auto& entry : file.arrays())
        if (entry.first.rfind(prefix, 0) == 0) arrays.push_back(entry.first);
    for (const auto& entry : file.allMeta())
        if (entry.first.rfind(prefix, 0) == 0) meta.push_back(entry.first);
    for (const std::string& name : arrays) file.erase(name);
    for (const std::string& key : meta) file.eraseMeta(key);
    interior.save(file, prefix);
    file.save(args.output);
    std::printf("mouth interior: %d exemplars of %dx%d from %zu frames of %zu clips (key scale %.4f)\n",
                interior.count(), aam::MouthInterior::kWidth, aam::MouthInterior::kHeight, samples.size(), ids.size(),
                double(interior.keyScale()));
    std::printf("wrote %s (%ld bytes)\n", args.output.c_str(), fileSize(args.output));
    return 0;
}

void defineAamFit(CLI::App& app, AamFitArgs& args) {
    app.footer("AAM parameters of every frame of a video, starting from its landmarks (dlib's).");
    app.add_option("MODEL", args.model, "an AAM file or a model file holding one under aam/")->required();
    app.add_option("VIDEO", args.video, "the video the landmarks were tracked in")->required();
    app.add_option("--landmarks", args.landmarksCsv, "landmarks of the video (mouthpiece landmarks)")
        ->type_name("LM.csv")
        ->required();
    app.add_option("-o,--output", args.output, "where to write the parameters (frame,p0,p1,...)")
        ->type_name("PARAMS.csv")
        ->required();
    defineParamSource(app, args.method);
    app.add_option("--shapes", args.shapesCsv, "also write the landmarks the parameters give (with their pose)")
        ->type_name("LM2.csv");
}

int runAamFit(const AamFitArgs& args) {
    const aam::AamModel model = aam::AamModel::load(args.model);
    const face::ParamSource source = face::parseParamSource(args.method);
    const Eigen::MatrixXf lm = io::readLandmarksCsv(args.landmarksCsv);
    const auto frames = face::readVideoFrames(args.video);
    if (Eigen::Index(frames.size()) != lm.rows())
        throw std::runtime_error("the video has " + std::to_string(frames.size()) + " frames, the landmarks " +
                                 std::to_string(lm.rows()));
    if (lm.cols() != model.meanShape().size())
        throw std::runtime_error("the landmarks have " + std::to_string(lm.cols() / 2) + " points, the AAM " +
                                 std::to_string(model.pointCount()));
    const aam::AamFitter fitter(model);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    Eigen::MatrixXf params = Eigen::MatrixXf::Constant(lm.rows(), model.paramCount(), nan);
    Eigen::MatrixXf shapes = Eigen::MatrixXf::Constant(lm.rows(), lm.cols(), nan);
    Progress progress("aam fit", frames.size());
    parallelFor(frames.size(), [&](size_t t) {
        if (lm.row(t).allFinite()) {
            const aam::Shape start = lm.row(t).transpose();
            const aam::FrameParams f = source == face::ParamSource::Fit ? fitter.fit(frames[t], start).frame
                                                                       : model.project(start, frames[t]);
            params.row(t) = f.params.transpose();
            shapes.row(t) = model.framedShape(f).transpose();
        }
        progress.advance();
    });
    progress.finish();
    io::writeFileAtomic(args.output, aam::formatParamsCsv(params));
    if (!args.shapesCsv.empty()) io::writeLandmarksCsv(args.shapesCsv, shapes);
    std::fprintf(stderr, "%zu frames -> %s\n", frames.size(), args.output.c_str());
    return 0;
}

void defineAamProject(CLI::App& app, AamProjectArgs& args) {
    app.footer("Adds AAM parameters (<id>/aam) for every frame of every clip to a corpus.");
    defineModelAndCorpus(app, args.model, args.corpus);
    app.add_option("-o,--output", args.output, "where to write the corpus with parameters")
        ->type_name("CORPUS2")
        ->required();
    defineParamSource(app, args.method);
    app.add_option("--max-sd", args.maxSd,
                   "mark frames unusable whose parameters lie beyond K standard deviations of the AAM's training "
                   "parameters (faces the model cannot explain; 0 keeps all)")
        ->type_name("K")
        ->check(atLeast(0));
    app.add_option("--centre", args.centre,
                   "clip: centre each clip's parameters on its own mean, removing per-session lighting and head "
                   "position that audio cannot predict (what training a talking face wants); none: keep them as "
                   "projected")
        ->type_name("C")
        ->check(CLI::IsMember({"clip", "none"}));
}

int runAamProject(const AamProjectArgs& args) {
    const double maxSd = args.maxSd;
    const std::string& centring = args.centre;
    const aam::AamModel model = aam::AamModel::load(args.model);
    const face::ParamSource source = face::parseParamSource(args.method);
    io::Corpus corpus = io::loadCorpus(args.corpus);
    const aam::AamFitter fitter(model);
    Progress progress("aam project", corpus.clips.size());
    std::vector<int> flagged(corpus.clips.size(), 0);
    parallelFor(corpus.clips.size(), [&](size_t c) {
        auto& clip = corpus.clips[c];
        clip.aam = face::clipParams(model, clip, face::readVideoFrames(clip.source), source, &fitter);
        if (maxSd > 0) flagged[c] = face::flagImplausibleFrames(model, clip, float(maxSd));
        if (centring == "clip") face::centreOnClipMean(clip);
        progress.advance();
    });
    progress.finish();
    for (size_t c = 0; c < corpus.clips.size(); ++c)
        if (flagged[c])
            std::fprintf(stderr, "%s: %d frames beyond %g sd of the AAM's parameters marked unusable\n",
                         corpus.clips[c].id.c_str(), flagged[c], maxSd);
    corpus.aamCentring = centring;
    io::saveCorpus(corpus, args.output);
    std::fprintf(stderr, "%zu clips, %d parameters per frame (centring: %s) -> %s\n", corpus.clips.size(),
                 model.paramCount(), centring.c_str(), args.output.c_str());
    return 0;
}

void defineAamEval(CLI::App& app, AamEvalArgs& args) {
    app.footer("Figures of an AAM on held-out clips: dimensions, landmark RMSE, PSNR, size.");
    defineModelAndCorpus(app, args.model, args.corpus);
    defineClipChoice(app, args.clipIds, args.listFile, "list", "held-out");
    app.add_flag("--no-fit", args.noFit, "skip the AAM search (projection figures only)");
    app.callback([&args] {
        if (args.clipIds.empty() && args.listFile.empty())
            throw CLI::ValidationError("give the held-out clips: --clips or --list");
    });
}

int runAamEval(const AamEvalArgs& args) {
    const aam::AamModel model = aam::AamModel::load(args.model);
    const io::Corpus corpus = io::loadCorpus(args.corpus);
    const auto clips = selectClips(corpus, args.listFile, args.clipIds, 0);
    const auto& s = model.stats();
    const auto& w = model.warp();
    std::printf("AAM %s: %ld bytes\n", args.model.c_str(), fileSize(args.model));
    std::printf("  dimensions: %d shape modes (%.1f%% variance), %d texture modes (%.1f%%), %d combined (%.1f%%)\n",
                s.shapeModes, 100 * s.shapeVariance, s.textureModes, 100 * s.textureVariance, model.paramCount(),
                100 * s.combinedVariance);
    std::printf("  texture: %dx%d frame, %d pixels inside the mesh, %d-bit basis; trained on %d shapes, %d textures\n",
                w.width(), w.height(), w.pixelCount(), model.parts().basisBits, s.trainingShapes, s.trainingTextures);
    const face::EvalFigures e = face::evaluateOnCorpus(model, corpus, clips, !args.noFit);
    std::printf("held-out: %zu clips (targets: landmark RMSE < 1.5 px, PSNR >= 30 dB)\n", clips.size());
    printTracking("project", e.projection);
    if (e.withFit) printTracking("fit", e.fit);
    std::printf("  dlib's own landmark jitter %.3f px\n", e.dlibJitter);
    return 0;
}

void defineAamGrid(CLI::App& app, AamGridArgs& args) {
    app.footer(
        "An image of frames of one clip: real frames (top row), their AAM reconstruction by projection, and by AAM "
        "search, each drawn over the real frame.");
    defineModelAndCorpus(app, args.model, args.corpus);
    app.add_option("--clip", args.clip, "clip to show")->type_name("ID")->required();
    app.add_option("--frames", args.frames, "frames, evenly spread over the clip")->type_name("N")->check(atLeast(1));
    app.add_option("-o,--output", args.output, "where to write the grid")->type_name("OUT.png")->required();
    app.add_flag("--full", args.full, "whole frames instead of the face region");
}

int runAamGrid(const AamGridArgs& args) {
    const aam::AamModel model = aam::AamModel::load(args.model);
    const io::Corpus corpus = io::loadCorpus(args.corpus);
    const io::CorpusClip* clip = corpus.find(args.clip);
    if (!clip) throw UsageError("clip '" + args.clip + "' is not in the corpus");
    const int n = args.frames;
    const auto frames = face::readVideoFrames(clip->source);
    const aam::AamFitter fitter(model);
    std::vector<aam::Image> real, projected, fitted;
    for (int i = 0; i < n; ++i) {
        Eigen::Index t = Eigen::Index((i + 0.5) * double(clip->frames()) / n);
        while (t < clip->frames() && !clip->landmarks.row(t).allFinite()) ++t;
        if (t >= clip->frames()) break;
        const aam::Shape lm = clip->landmarks.row(t).transpose();
        real.push_back(frames[t]);
        projected.push_back(frames[t]);
        model.renderOver(model.project(lm, frames[t]), projected.back());
        fitted.push_back(frames[t]);
        model.renderOver(fitter.fit(frames[t], lm).frame, fitted.back());
    }
    if (real.empty()) throw std::runtime_error("clip '" + clip->id + "' has no usable frame");
    // Cropped to the face at the reference pose (with a margin) so the detail shows.
    const auto pts = Eigen::Map<const Eigen::Matrix2Xf>(model.meanShape().data(), 2, model.pointCount());
    const Eigen::Vector2f lo = pts.rowwise().minCoeff(), hi = pts.rowwise().maxCoeff(), size = hi - lo;
    const int x = int(lo.x() - 0.3f * size.x()), y = int(lo.y() - 0.3f * size.y());
    const int w = int(1.6f * size.x()), h = int(1.6f * size.y());
    std::vector<aam::Image> all;
    for (const auto* row : {&real, &projected, &fitted})
        for (const auto& im : *row) all.push_back(args.full ? im : aam::crop(im, x, y, w, h));
    writePng(args.output, aam::tile(all, int(real.size())));
    std::fprintf(stderr, "%zu frames of %s -> %s\n", real.size(), clip->id.c_str(), args.output.c_str());
    return 0;
}

}  // namespace mp::cli

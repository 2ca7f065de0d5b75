#include "cli/cmd_synth.hpp"

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "aam/params_csv.hpp"
#include "cli/avatar_export.hpp"
#include "cli/option_checks.hpp"
#include "io/atomic_file.hpp"
#include "io/landmarks_csv.hpp"
#include "media/audio_file.hpp"
#include "synth/face.hpp"
#include "synth/synthesizer.hpp"

namespace mp::cli {

namespace {

// Streams the recording through the live synthesiser in 10 ms chunks, as a
// microphone would deliver it.
synth::SynthResult streamRecording(const synth::Model& model, const media::AudioData& audio) {
    synth::StreamingSynthesizer stream(model, audio.sampleRate);
    std::vector<float> params, landmarks, variance;
    synth::SynthResult r;
    auto collect = [&](const synth::StreamFrame& f) {
        if (f.avatar) r.avatar.push_back(*f.avatar);
        params.insert(params.end(), f.params, f.params + model.paramCount());
        landmarks.insert(landmarks.end(), f.landmarks, f.landmarks + 2 * model.landmarkCount());
        variance.push_back(f.variance);
    };
    const size_t chunk = std::max<size_t>(1, size_t(audio.sampleRate / 100));
    for (size_t i = 0; i < audio.samples.size(); i += chunk)
        stream.push(audio.samples.data() + i, std::min(chunk, audio.samples.size() - i), collect);
    stream.finish(collect);
    const Eigen::Index T = Eigen::Index(variance.size());
    if (T == 0) throw std::invalid_argument("audio too short: not one frame");
    using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    r.fps = model.fps();
    r.params = Eigen::Map<RowMat>(params.data(), T, model.paramCount());
    r.landmarks = Eigen::Map<RowMat>(landmarks.data(), T, 2 * model.landmarkCount());
    r.variance = Eigen::Map<Eigen::VectorXf>(variance.data(), T);
    return r;
}

// The parameters at the video rate of the AAM (25 Hz) for rendering: the
// frame nearest each video frame's centre.
Eigen::MatrixXf atVideoRate(const synth::Model& model, const synth::SynthResult& r) {
    if (r.fps <= synth::Model::kVideoFps) return r.params;
    const synth::FrameRates rates = model.frameRates();
    Eigen::MatrixXf out(rates.videoFrames(r.frames()), r.params.cols());
    for (Eigen::Index t = 0; t < out.rows(); ++t) out.row(t) = r.params.row(rates.encoderFrame(t));
    return out;
}

}  // namespace

void defineSynth(CLI::App& app, SynthArgs& args) {
    app.footer(
        "Synthesises the face for a recording: log-mel frames every 10 ms -> the encoder's latent points -> AAM "
        "parameters -> landmarks, at 100 frames per second (CSV rows); --init hmm or --iterations N give the "
        "paper's SGPLVM B or refined A at the video rate (25 Hz). The video is rendered at 25 fps.");
    app.add_option("MODEL", args.model, "a model file (.mpm)")->required();
    app.add_option("IN", args.input, "audio: WAV/FLAC, or a video file's audio track")->required();
    CLI::Option* video =
        app.add_option("-o,--output", args.video, "render the synthesised face as H.264 video with the input's audio")
            ->type_name("OUT.mp4");
    app.add_option("--side-by-side", args.render.sideBySidePath,
                   "put this video (e.g. IN itself) beside the synthesised face")
        ->type_name("VIDEO")
        ->needs(video);
    app.add_option("--face", args.face,
                   "draw this face (made by `mouthpiece face`) with the model's motion; --landmarks then gives its "
                   "landmarks")
        ->type_name("FACE.mpf");
    app.add_option("--params", args.paramsCsv, "write the AAM parameters (frame,p0,p1,...)")->type_name("P.csv");
    app.add_option("--landmarks", args.landmarksCsv,
                   "write the landmarks (frame,x0,y0,...,x67,y67) in video-frame pixels")
        ->type_name("LM.csv");
    app.add_option("--blendshapes", args.blendshapes,
                   "write the avatar channels: ARKit blend shapes as a Live Link Face CSV, or blend shapes, "
                   "visemes and mouthOpen as JSON")
        ->type_name("OUT.csv|OUT.json");
    CLI::Option* init =
        app.add_option("--init", args.init, "latent initialisation: the encoder (SGPLVM A) or HMM/Viterbi (SGPLVM B)")
            ->type_name("bc|hmm")
            ->check(parsedBy(synth::parseLatentInit, "bc|hmm"));
    CLI::Option* iterations =
        app.add_option("--iterations", args.iterations,
                       "refinement iterations under the GP likelihood and dynamics (0: none, the most accurate on "
                       "held-out clips)")
            ->type_name("N")
            ->check(between(0, synth::kMaxRefineIterations));
    app.add_flag("--stream", args.stream, "stream the audio through the live synthesiser in 10 ms chunks")
        ->excludes(init)
        ->excludes(iterations);
    app.callback([&args] {
        if (args.video.empty() && args.paramsCsv.empty() && args.landmarksCsv.empty() && args.blendshapes.empty())
            throw CLI::ValidationError("nothing to write: give -o OUT.mp4, --params, --landmarks and/or --blendshapes");
        const std::string& b = args.blendshapes;
        if (!b.empty() && !isAvatarChannelsPath(b))
            throw CLI::ValidationError("--blendshapes: write OUT.csv (Live Link Face) or OUT.json, got '" + b + "'");
    });
}

int runSynth(const SynthArgs& args) {
    synth::Model model = synth::Model::load(args.model);
    if (!args.face.empty()) synth::attachFace(model, synth::Face::load(args.face));
    if (!args.blendshapes.empty() && !model.avatar)
        throw std::invalid_argument(args.model + " has no avatar calibration (it predates them): retrain it to write "
                                    "blend shapes");
    const media::AudioData audio = media::readAudio(args.input);
    const auto start = std::chrono::steady_clock::now();
    synth::SynthResult r;
    if (args.stream) {
        r = streamRecording(model, audio);
    } else {
        synth::SynthOptions opt;
        opt.init = synth::parseLatentInit(args.init);
        opt.refineIterations = args.iterations;
        r = synth::synthesize(model, audio.samples.data(), audio.samples.size(), audio.sampleRate, opt);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!args.paramsCsv.empty()) io::writeFileAtomic(args.paramsCsv, aam::formatParamsCsv(r.params));
    if (!args.landmarksCsv.empty()) io::writeLandmarksCsv(args.landmarksCsv, r.landmarks);
    if (!args.blendshapes.empty()) writeAvatarChannels(args.blendshapes, r.avatar, r.fps);
    if (!args.video.empty()) {
        RenderOptions opt = args.render;
        opt.audioPath = args.input;
        opt.fps = synth::Model::kVideoFps;
        renderParamsVideo(model.drawn(), atVideoRate(model, r), args.video, opt);
    }
    std::fprintf(stderr, "%d frames at %g fps (%.2f s of audio) in %.3f s; mean predictive variance %.4g\n",
                 r.frames(), r.fps, r.frames() / r.fps, seconds, r.variance.mean());
    return 0;
}

}  // namespace mp::cli

#include "cli/cmd_synth.hpp"

#include <chrono>
#include <cstdio>

#include "aam/params_csv.hpp"
#include "cli/option_checks.hpp"
#include "io/atomic_file.hpp"
#include "io/landmarks_csv.hpp"
#include "media/audio_file.hpp"
#include "synth/synthesizer.hpp"

namespace mp::cli {

namespace {

// Streams the recording through the live synthesiser in 10 ms chunks, as a
// microphone would deliver it.
synth::SynthResult streamRecording(const synth::Model& model, const media::AudioData& audio, int lookahead,
                                   int iterations) {
    synth::StreamingSynthesizer stream(model, audio.sampleRate, lookahead, iterations);
    std::vector<float> params, landmarks, variance;
    auto collect = [&](const synth::StreamFrame& f) {
        params.insert(params.end(), f.params, f.params + model.paramCount());
        landmarks.insert(landmarks.end(), f.landmarks, f.landmarks + 2 * model.landmarkCount());
        variance.push_back(f.variance);
    };
    const size_t chunk = std::max<size_t>(1, size_t(audio.sampleRate / 100));
    for (size_t i = 0; i < audio.samples.size(); i += chunk)
        stream.push(audio.samples.data() + i, std::min(chunk, audio.samples.size() - i), collect);
    stream.finish(collect);
    const Eigen::Index T = Eigen::Index(variance.size());
    if (T == 0) throw std::invalid_argument("audio too short: not one 40 ms frame");
    using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    synth::SynthResult r;
    r.params = Eigen::Map<RowMat>(params.data(), T, model.paramCount());
    r.landmarks = Eigen::Map<RowMat>(landmarks.data(), T, 2 * model.landmarkCount());
    r.variance = Eigen::Map<Eigen::VectorXf>(variance.data(), T);
    return r;
}

}  // namespace

void defineSynth(CLI::App& app, SynthArgs& args) {
    app.footer(
        "Synthesises the face for a recording: MFCC -> latent points (back-constraint or HMM/Viterbi "
        "initialisation, refined under the GP likelihood and dynamics) -> AAM parameters -> landmarks.");
    app.add_option("MODEL", args.model, "a model file (.mpm)")->required();
    app.add_option("IN", args.input, "audio: WAV/FLAC, or a video file's audio track")->required();
    CLI::Option* video =
        app.add_option("-o,--output", args.video, "render the synthesised face as H.264 video with the input's audio")
            ->type_name("OUT.mp4");
    app.add_option("--side-by-side", args.render.sideBySidePath,
                   "put this video (e.g. IN itself) beside the synthesised face")
        ->type_name("VIDEO")
        ->needs(video);
    app.add_option("--params", args.paramsCsv, "write the AAM parameters (frame,p0,p1,...)")->type_name("P.csv");
    app.add_option("--landmarks", args.landmarksCsv,
                   "write the landmarks (frame,x0,y0,...,x67,y67) in video-frame pixels")
        ->type_name("LM.csv");
    app.add_option("--init", args.init, "latent initialisation: back-constraint (SGPLVM A) or HMM/Viterbi (SGPLVM B)")
        ->type_name("bc|hmm")
        ->check(parsedBy(synth::parseLatentInit, "bc|hmm"));
    app.add_option("--lookahead", args.lookahead,
                   "stream the audio through the live synthesiser with K frames of look-ahead (0: back-constraint "
                   "only); without it the whole recording is synthesised offline")
        ->type_name("K")
        ->check(between(0, synth::kMaxLookahead));
    app.add_option("--iterations", args.iterations,
                   "refinement iterations under the GP likelihood and dynamics (default: 0 offline, the "
                   "back-constraint alone, which is the most accurate on held-out GRID clips; 5 per frame with "
                   "--lookahead)")
        ->type_name("N")
        ->check(between(0, synth::kMaxRefineIterations));
    app.callback([&args] {
        if (args.video.empty() && args.paramsCsv.empty() && args.landmarksCsv.empty())
            throw CLI::ValidationError("nothing to write: give -o OUT.mp4, --params and/or --landmarks");
        if (args.lookahead && args.init != "bc")
            throw CLI::ValidationError("--lookahead", "streaming synthesis initialises from the back-constraint");
    });
}

int runSynth(const SynthArgs& args) {
    const synth::Model model = synth::Model::load(args.model);
    const media::AudioData audio = media::readAudio(args.input);
    const auto start = std::chrono::steady_clock::now();
    synth::SynthResult r;
    if (args.lookahead) {
        r = streamRecording(model, audio, *args.lookahead, refinementIterations(args));
    } else {
        synth::SynthOptions opt;
        opt.init = synth::parseLatentInit(args.init);
        opt.refineIterations = refinementIterations(args);
        r = synth::synthesize(model, audio.samples.data(), audio.samples.size(), audio.sampleRate, opt);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!args.paramsCsv.empty()) io::writeFileAtomic(args.paramsCsv, aam::formatParamsCsv(r.params));
    if (!args.landmarksCsv.empty()) io::writeLandmarksCsv(args.landmarksCsv, r.landmarks);
    if (!args.video.empty()) {
        RenderOptions opt = args.render;
        opt.audioPath = args.input;
        renderParamsVideo(model.aam, r.params, args.video, opt);
    }
    std::fprintf(stderr, "%d frames (%.2f s of audio) in %.3f s; mean predictive variance %.4g\n", r.frames(),
                 r.frames() / synth::SynthResult::kFps, seconds, r.variance.mean());
    return 0;
}

}  // namespace mp::cli

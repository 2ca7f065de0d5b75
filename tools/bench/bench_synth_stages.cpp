// Per-frame cost of live synthesis, split into its stages, each timed on its
// own through the public APIs (the library carries no timing hooks): the
// front end (log-mel filterbank + live normalisation, fed 128-sample chunks
// as an AudioWorklet delivers them), the encoder's streaming forward, the GP
// mean (and variance) of the AAM parameters, and the AAM shape. Then the
// whole StreamingSynthesizer for comparison, and the model's load time from
// bytes. Portable: the same source runs natively and as WebAssembly under
// Node (tools/bench/bench_synth.mjs drives both and prints them side by side).
//
// usage: bench_synth_stages MODEL PCM.f32 RATE [SECONDS=1]
//   PCM.f32: raw mono float32 little-endian samples at RATE Hz.
//   SECONDS: CPU time spent per figure; each is the best of its repetitions.
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#ifdef __EMSCRIPTEN__
#include <emscripten/emscripten.h>
#endif

#include "gp/sgplvm_inference.hpp"
#include "nn/streaming.hpp"
#include "io/atomic_file.hpp"
#include "synth/front_end.hpp"
#include "synth/synthesizer.hpp"

using namespace mp;

namespace {

constexpr size_t kQuantum = 128;
double gMinSeconds = 1.0;

// CPU time of this process: on a shared machine wall time counts other jobs
// too. Emscripten's clocks are wall clocks, so under Node ask Node.
#ifdef __EMSCRIPTEN__
EM_JS(double, cpuSeconds, (), {
    const u = process.cpuUsage();
    return (u.user + u.system) / 1e6;
});
#else
double cpuSeconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
#endif

// Best CPU time of `run` over repetitions filling gMinSeconds (at least 3);
// the best is the figure least disturbed by other jobs.
double bestSeconds(const std::function<void()>& run) {
    run();  // warm-up
    double best = 1e30, total = 0;
    for (int reps = 0; total < gMinSeconds || reps < 3; ++reps) {
        const double t0 = cpuSeconds();
        run();
        const double dt = cpuSeconds() - t0;
        best = std::min(best, dt);
        total += dt;
    }
    return best;
}

void printRow(const char* what, double secondsPerFrame) { std::printf("  %-44s %9.1f us\n", what, secondsPerFrame * 1e6); }

}  // namespace

int main(int argc, char** argv) try {
    if (argc < 4) {
        std::fprintf(stderr, "usage: %s MODEL PCM.f32 RATE [SECONDS=1]\n", argv[0]);
        return 2;
    }
    const std::vector<uint8_t> modelBytes = io::readFile(argv[1]);
    const std::vector<uint8_t> raw = io::readFile(argv[2]);
    const double rate = std::stod(argv[3]);
    gMinSeconds = argc > 4 ? std::stod(argv[4]) : 1.0;
    std::vector<float> pcm(raw.size() / sizeof(float));
    std::copy_n(reinterpret_cast<const float*>(raw.data()), pcm.size(), pcm.data());

    synth::Model model;
    const double loadSeconds = bestSeconds([&] { model = synth::Model::fromBytes(modelBytes.data(), modelBytes.size()); });
    const gp::SgplvmInference& sg = model.sgplvm;

    // Stage 1: the front end over the whole recording.
    std::vector<float> features;
    const double frontEnd = bestSeconds([&] {
        synth::FrontEnd fe(model.front, rate);
        features.clear();
        for (size_t i = 0; i < pcm.size(); i += kQuantum) fe.push(pcm.data() + i, std::min(kQuantum, pcm.size() - i), features);
        fe.finish(features);
    });
    const size_t D = size_t(model.front.dim());
    const int T = int(features.size() / D);
    if (T < 1) throw std::invalid_argument("the recording is too short");

    // Stage 2: the encoder, one frame in, one latent point out.
    gp::Mat X(T, sg.latentDim());
    const double encode = bestSeconds([&] {
        nn::StreamingNetwork net(model.encoder);
        Eigen::RowVectorXf x(sg.latentDim());
        int n = 0;
        for (int t = 0; t < T; ++t)
            if (net.push(features.data() + size_t(t) * D, x.data())) X.row(n++) = x.cast<double>();
        while (net.flush(x.data())) X.row(n++) = x.cast<double>();
    });

    // Stages 3 and 4: GP mean (with the variance the stream reports) and AAM shape.
    gp::Mat Z(T, sg.visualDim());
    const double gpMean = bestSeconds([&] {
        for (int t = 0; t < T; ++t) sg.predictVisual(X.row(t), Z.row(t), true);
    });
    const Eigen::MatrixXf Zf = Z.cast<float>().transpose();  // one column per frame
    Eigen::MatrixXf shapes(2 * model.landmarkCount(), T);
    const double aamShape = bestSeconds([&] {
        for (int t = 0; t < T; ++t) model.aam.shapeFromParams(Zf.col(t).data(), shapes.col(t).data());
    });
    const double total = bestSeconds([&] {
        synth::StreamingSynthesizer stream(model, rate);
        int frames = 0;
        const synth::FrameCallback count = [&](const synth::StreamFrame&) { ++frames; };
        for (size_t i = 0; i < pcm.size(); i += kQuantum) stream.push(pcm.data() + i, std::min(kQuantum, pcm.size() - i), count);
        stream.finish(count);
    });

    std::printf("model load (from bytes in memory): %.1f ms\n", loadSeconds * 1e3);
    std::printf("per %.0f ms frame, %d frames of %.0f Hz audio in %zu-sample chunks (encoder: %lld multiply-adds):\n",
                1e3 * model.front.frameSeconds(), T, rate, kQuantum, static_cast<long long>(model.encoder.multiplyAdds()));
    printRow("front end: log-mel + live normalisation", frontEnd / T);
    printRow("encoder (streaming forward)", encode / T);
    printRow("GP mean (+ variance) of the AAM parameters", gpMean / T);
    printRow("AAM shape", aamShape / T);
    printRow("whole StreamingSynthesizer", total / T);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_synth_stages: %s\n", e.what());
    return 1;
}

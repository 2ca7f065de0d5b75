// Per-frame cost of live synthesis, split into its stages, each timed on its
// own through the public APIs (the library carries no timing hooks): MFCC +
// running CMVN (the audio front end, fed 128-sample chunks as an AudioWorklet
// delivers them), the latent step (back-constraint, then refinement of a
// lookahead + 1 frame window per frame), the GP mean (and variance) of the
// AAM parameters, and the AAM shape. Then the whole StreamingSynthesizer for
// comparison, and the model's load time from bytes. Portable: the same source
// runs natively and as WebAssembly under Node (tools/bench/bench_synth.mjs
// drives both and prints them side by side).
//
// usage: bench_synth_stages MODEL PCM.f32 RATE [LOOKAHEAD=2] [ITERATIONS=0,3,5,10,20] [SECONDS=1]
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

#include "gp/mlp.hpp"
#include "gp/sgplvm_inference.hpp"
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

std::vector<int> parseList(const std::string& text) {
    std::vector<int> v;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');) v.push_back(std::stoi(item));
    return v;
}

void printRow(const char* what, double secondsPerFrame) { std::printf("  %-44s %9.1f us\n", what, secondsPerFrame * 1e6); }

}  // namespace

int main(int argc, char** argv) try {
    if (argc < 4) {
        std::fprintf(stderr, "usage: %s MODEL PCM.f32 RATE [LOOKAHEAD=2] [ITERATIONS=0,3,5,10,20] [SECONDS=1]\n", argv[0]);
        return 2;
    }
    const std::vector<uint8_t> modelBytes = io::readFile(argv[1]);
    const std::vector<uint8_t> raw = io::readFile(argv[2]);
    const double rate = std::stod(argv[3]);
    const int lookahead = argc > 4 ? std::stoi(argv[4]) : 2;
    const std::vector<int> iterationCounts = parseList(argc > 5 ? argv[5] : "0,3,5,10,20");
    gMinSeconds = argc > 6 ? std::stod(argv[6]) : 1.0;
    std::vector<float> pcm(raw.size() / sizeof(float));
    std::copy_n(reinterpret_cast<const float*>(raw.data()), pcm.size(), pcm.data());

    synth::Model model;
    const double loadSeconds = bestSeconds([&] { model = synth::Model::fromBytes(modelBytes.data(), modelBytes.size()); });
    const gp::SgplvmInference& sg = model.sgplvm;

    // Stage 1: the audio front end over the whole recording.
    Eigen::MatrixXf features;
    const double frontEnd = bestSeconds([&] {
        synth::AudioFrontEnd fe(model.mfcc, model.cmvn, rate);
        std::vector<float> out;
        out.reserve(pcm.size() / 100);
        for (size_t i = 0; i < pcm.size(); i += kQuantum) fe.push(pcm.data() + i, std::min(kQuantum, pcm.size() - i), out);
        fe.finish(out);
        features = Eigen::Map<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            out.data(), Eigen::Index(out.size() / fe.dim()), fe.dim());
    });
    const int T = int(features.rows());
    if (T <= lookahead + 1) throw std::invalid_argument("the recording is too short for this look-ahead");
    const gp::Mat Y = features.cast<double>();

    // Stage 2a: the back-constraint, one context window per frame.
    gp::Mat X0(T, sg.latentDim());
    const gp::Mat U = gp::contextWindows(Y, sg.past(), sg.future());
    const double encode = bestSeconds([&] {
        for (int t = 0; t < T; ++t) sg.encode(U.row(t), X0.row(t));
    });

    // Stage 2b: refinement of each frame's window, anchored on the previous output.
    const int window = lookahead + 1, windows = T - lookahead;
    std::vector<double> refine;
    gp::Mat X;
    for (int iterations : iterationCounts) {
        gp::LatentRefiner refiner(sg, window);
        gp::Mat winX(window, sg.latentDim()), winY(window, sg.audioDim());
        Eigen::RowVectorXd prev(sg.latentDim());
        refine.push_back(iterations == 0 || lookahead == 0 ? 0.0 : bestSeconds([&] {
            X = X0;
            for (int t = 0; t < windows; ++t) {
                winX = X.middleRows(t, window);
                winY = Y.middleRows(t, window);
                refiner.refine(winY, winX, iterations, t > 0 ? &prev : nullptr);
                X.middleRows(t, window) = winX;
                prev = X.row(t);
            }
        }) / windows);
    }

    // Stages 3 and 4: GP mean (with the variance the stream reports) and AAM shape.
    gp::Mat Z(T, sg.visualDim());
    const double gpMean = bestSeconds([&] {
        for (int t = 0; t < T; ++t) sg.predictVisual(X0.row(t), Z.row(t), true);
    });
    const Eigen::MatrixXf Zf = Z.cast<float>().transpose();  // one column per frame
    Eigen::MatrixXf shapes(2 * model.landmarkCount(), T);
    const double aamShape = bestSeconds([&] {
        for (int t = 0; t < T; ++t) model.aam.shapeFromParams(Zf.col(t).data(), shapes.col(t).data());
    });

    std::printf("model load (from bytes in memory): %.1f ms\n", loadSeconds * 1e3);
    std::printf("per 40 ms frame, %d frames of %.0f Hz audio in %zu-sample chunks, look-ahead %d:\n", T, rate, kQuantum,
                lookahead);
    printRow("MFCC + running CMVN", frontEnd / T);
    printRow("latent: back-constraint", encode / T);
    for (size_t i = 0; i < iterationCounts.size(); ++i) {
        const std::string what = "latent: refinement, " + std::to_string(iterationCounts[i]) + " iterations";
        printRow(what.c_str(), refine[i]);
    }
    printRow("GP mean (+ variance) of the AAM parameters", gpMean / T);
    printRow("AAM shape", aamShape / T);

    std::printf("whole StreamingSynthesizer, per frame:\n");
    for (int iterations : iterationCounts) {
        const double total = bestSeconds([&] {
            synth::StreamingSynthesizer stream(model, rate, lookahead, iterations);
            int frames = 0;
            const synth::FrameCallback count = [&](const synth::StreamFrame&) { ++frames; };
            for (size_t i = 0; i < pcm.size(); i += kQuantum) stream.push(pcm.data() + i, std::min(kQuantum, pcm.size() - i), count);
            stream.finish(count);
        });
        const std::string what = std::to_string(iterations) + " iterations";
        printRow(what.c_str(), total / T);
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_synth_stages: %s\n", e.what());
    return 1;
}

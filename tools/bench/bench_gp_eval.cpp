// Cost of one SGPLVM training objective + gradient evaluation at corpus scale,
// on synthetic data of the given size (the cost does not depend on the values).
// Prints the mean time per evaluation and the share of each term, then the
// per-frame cost of the synthesis calls (they depend on M and the dimensions, not N).
//
//   bench_gp_eval [frames=30000] [inducing=200] [dyn_inducing=100] [evals=3]
//                 [audio_dim=65] [visual_dim=30] [approx=fitc]
#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <string>

#include "gp/sgplvm.hpp"
#include "gp/sgplvm_inference.hpp"
#include "synthetic_sequences.hpp"

using namespace mp::gp;

namespace {
double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double cpuNow() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// Mean wall and CPU seconds per call (CPU time is the fair figure on a busy machine).
struct Timing {
    double wall, cpu;
};
template <class F>
Timing timeIt(int reps, F&& f) {
    const double w0 = now(), c0 = cpuNow();
    for (int i = 0; i < reps; ++i) f();
    return {(now() - w0) / reps, (cpuNow() - c0) / reps};
}
}  // namespace

int main(int argc, char** argv) {
    auto arg = [&](int i, int def) { return argc > i ? std::atoi(argv[i]) : def; };
    const int N = arg(1, 30000), M = arg(2, 200), Md = arg(3, 100), evals = arg(4, 3), Dy = arg(5, 65),
              Dz = arg(6, 30);
    const Approx approx = parseApprox(argc > 7 ? argv[7] : "fitc");
    const auto [audio, visual] = syntheticSequences(N, 100, Dy, Dz);
    SgplvmConfig cfg;  // defaults: q = 8, RBF-ARD + bias
    cfg.approx = approx;
    cfg.numInducing = M;
    cfg.dynamicsInducing = Md;
    cfg.maxIterations = 0;
    const double t0 = now();
    const SgplvmModel m = trainSgplvm(audio, visual, cfg);
    std::printf("setup (data, PCA): %.2f s\n", now() - t0);
    const SgplvmObjective obj(m.data, cfg, m.params);
    const Vec theta = obj.pack(m.params);
    Vec g(theta.size());
    std::printf("N=%d Dy=%d Dz=%d q=%d M=%d Mdyn=%d approx=%s params=%d\n", N, Dy, Dz, cfg.latentDim, M, Md,
                approxName(approx), obj.numParams());
    const Timing full = timeIt(evals, [&] { obj(theta, g); });
    std::printf("objective+gradient: %.3f s CPU, %.3f s wall per evaluation (mean of %d)\n", full.cpu, full.wall,
                evals);

    // Breakdown of one evaluation.
    const SgplvmParams& p = m.params;
    const Mat X = m.X;
    GpGradient ga;
    const Timing tA = timeIt(evals, [&] {
        gpLogLikelihood(p.audio.kernel, p.audio.logBeta, X, m.data.Y, approx, p.audio.inducing, &ga);
    });
    const Timing tZ = timeIt(evals, [&] {
        gpLogLikelihood(p.visual.kernel, p.visual.logBeta, X, m.data.Z, approx, p.visual.inducing, &ga);
    });
    Mat dX = Mat::Zero(X.rows(), X.cols());
    const Timing tD = timeIt(evals, [&] {
        dynamicsLogPrior(p.dyn.kernel, p.dyn.logBeta, X, m.data.transitions, approx, p.dyn.inducing, &dX, &ga);
    });
    std::printf("  CPU s: audio GP %.3f, visual GP %.3f, dynamics GP %.3f\n", tA.cpu, tZ.cpu, tD.cpu);

    // Synthesis side: a 10-frame window.
    const SgplvmInference inf = SgplvmInference::fromModel(m, 300);
    const int T = 10, reps = 2000;
    const Mat Yw = m.data.Y.topRows(T).rowwise() + m.data.audioMean;
    Mat Xw = m.X.topRows(T), Zw(T, Dz), Gw(T, cfg.latentDim);
    const Timing mean = timeIt(reps, [&] { inf.predictVisual(Xw.row(0), Zw.row(0)); });
    const Timing var = timeIt(reps, [&] { inf.predictVisual(Xw.row(0), Zw.row(0), true); });
    const Timing obj10 = timeIt(reps / 10, [&] { inf.testLogDensity(Xw, Yw, nullptr, &Gw); });
    LatentRefiner refiner(inf, T);
    const Timing ref = timeIt(reps / 100, [&] {
        Mat X = Xw;
        refiner.refine(Yw, X, 5);
    });
    std::printf("synthesis (CPU us): visual mean %.1f, mean+variance %.1f, test objective+gradient "
                "over %d frames %.1f, refine %d frames x 5 SCG iterations %.1f\n",
                1e6 * mean.cpu, 1e6 * var.cpu, T, 1e6 * obj10.cpu, T, 1e6 * ref.cpu);
    return 0;
}

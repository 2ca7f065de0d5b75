// Time per SGPLVM training iteration against frames and MPI ranks, the
// latent held fixed as `mouthpiece train` fits it (FITC, M = 200 inducing
// points per observation GP, 100 for the dynamics). Run plain, or under
// `mpirun -np K` to shard the frames across K ranks (gp/data_parallel.hpp);
// tools/bench/bench_gp_ranks.sh runs both and 1, 2 and 4 ranks. The
// objective after the iterations shows that every way gives the same fit.
//
//   bench_gp_ranks [iterations=5] [frames...=8000 16000 33000]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <vector>

#include "common/random.hpp"
#include "distributed/mpi_world.hpp"
#include "gp/sgplvm.hpp"
#include "synthetic_sequences.hpp"

using namespace mp;

namespace {
double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
}  // namespace

int main(int argc, char** argv) {
    const int iterations = argc > 1 ? std::atoi(argv[1]) : 5;
    std::vector<int> sizes;
    for (int i = 2; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
    if (sizes.empty()) sizes = {8000, 16000, 33000};
    std::optional<distributed::MpiWorld> world;
    if (distributed::launchedByMpirun()) world.emplace();
    const bool lead = !world || world->rank() == 0;
    if (lead)
        std::printf("%-8s %-8s %-11s %-7s %-12s %-12s %s\n", "mode", "frames", "iterations", "evals", "s_per_iter",
                    "s_per_eval", "objective");
    for (const int N : sizes) {
        // The shipped model's dimensions: 40 log-mel bands, 30 AAM parameters, q = 8, sequences of about 75 frames.
        const auto data = syntheticSequences(N, 75, 40, 30);
        gp::SgplvmConfig cfg;
        cfg.maxIterations = iterations;
        cfg.learnLatent = false;
        Rng rng(2);
        gp::Mat X0(N, cfg.latentDim);
        for (int i = 0; i < X0.size(); ++i) X0.data()[i] = rng.normal();
        const double t0 = now();
        const gp::SgplvmModel m = gp::trainSgplvm(data.audio, data.visual, cfg, X0, nullptr, {}, {},
                                                  world ? world->dataParallel() : gp::DataParallel{});
        const double seconds = now() - t0;
        if (lead)
            std::printf("%-8s %-8d %-11d %-7d %-12.3f %-12.3f %.10g\n",
                        world ? (std::to_string(world->size()) + "-rank").c_str() : "plain", N,
                        m.optimisation.iterations, m.optimisation.evaluations,
                        seconds / std::max(1, m.optimisation.iterations),
                        seconds / std::max(1, m.optimisation.evaluations), m.optimisation.objective);
        std::fflush(stdout);
    }
    return 0;
}

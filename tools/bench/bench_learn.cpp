// Training speed of the encoder with libtorch: input frames per second
// through forward, backward and the AdamW step, on 1 and 2 threads, for the
// TCN and MLP sizes the encoder uses (bench_nn times the forward alone).
// Random data of the real shapes: 40 log-mel channels at 100 Hz, 3 s
// sequences, batches of 8. Usage: bench_learn [EPOCHS]
// On a machine busy with other work, run it with OMP_WAIT_POLICY=PASSIVE:
// OpenMP's spinning threads otherwise make 2 threads several times slower.
#include <cstdio>
#include <cstdlib>
#include <random>

#include "bench_networks.hpp"
#include "learn/trainer.hpp"

namespace {

using mp::nn::Frames;

Frames noise(Eigen::Index T, Eigen::Index D, std::mt19937_64& rng) {
    std::normal_distribution<float> n(0, 1);
    Frames x(T, D);
    for (Eigen::Index k = 0; k < x.size(); ++k) x.data()[k] = n(rng);
    return x;
}

}  // namespace

int main(int argc, char** argv) {
    const int epochs = argc > 1 ? std::atoi(argv[1]) : 3;
    const int D = 40, O = 16, T = 300, sequences = 32;
    std::mt19937_64 rng(1);
    auto data = std::make_shared<std::vector<mp::learn::Sample>>();
    for (int i = 0; i < sequences; ++i) data->push_back({noise(T, D, rng), noise(T, O, rng), {}});
    std::printf("%-20s %10s %16s %16s\n", "network", "params", "frames/s 1 thr", "frames/s 2 thr");
    for (const auto& c : mp::bench::benchNetworks(D, O)) {
        double fps[2];
        for (int threads : {1, 2}) {
            mp::learn::Encoder enc(c.spec, {0.1, 1e-2, 1, threads});
            mp::learn::TrainOptions o;
            o.epochs = epochs;
            o.batchSize = 8;
            const auto r = mp::learn::train(enc, data->size(), mp::learn::fixedSamples(data), o);
            long frames = 0;
            for (const auto& e : r.history) frames += e.frames;
            fps[threads - 1] = double(frames) / r.seconds;
        }
        std::printf("%-20s %10lld %16.0f %16.0f\n", c.name, (long long)c.spec.parameterCount(), fps[0], fps[1]);
    }
    return 0;
}

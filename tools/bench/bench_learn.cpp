// Speed of the encoder: training frames per second with libtorch (forward,
// backward and AdamW step; 1 and 2 threads) and the portable nn forward per
// frame, offline and streaming, for the TCN and MLP sizes the encoder uses.
// Random data of the real shapes: 40 log-mel channels at 100 Hz, 3 s
// sequences, batches of 8. Usage: bench_learn [EPOCHS]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "learn/trainer.hpp"
#include "nn/streaming.hpp"

namespace {

using mp::nn::Frames;

Frames noise(Eigen::Index T, Eigen::Index D, std::mt19937_64& rng) {
    std::normal_distribution<float> n(0, 1);
    Frames x(T, D);
    for (Eigen::Index k = 0; k < x.size(); ++k) x.data()[k] = n(rng);
    return x;
}

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

}  // namespace

int main(int argc, char** argv) {
    const int epochs = argc > 1 ? std::atoi(argv[1]) : 3;
    const int D = 40, O = 16, T = 300, sequences = 32;
    std::mt19937_64 rng(1);
    auto data = std::make_shared<std::vector<mp::learn::Sample>>();
    for (int i = 0; i < sequences; ++i) data->push_back({noise(T, D, rng), noise(T, O, rng), {}});
    struct Case {
        const char* name;
        mp::nn::Spec spec;
    };
    const Case cases[] = {{"tcn C=64 B=5 F=4", mp::nn::tcnSpec(D, 64, 5, O, 3, 4)},
                          {"tcn C=128 B=5 F=4", mp::nn::tcnSpec(D, 128, 5, O, 3, 4)},
                          {"mlp 2x256 P=12 F=8", mp::nn::mlpSpec(D, 12, 8, {256, 256}, O)}};
    std::printf("%-20s %10s %9s | %-24s %-24s\n", "network", "MACs/frame", "params", "train frames/s (1, 2 thr)",
                "nn us/frame (offline, stream)");
    for (const Case& c : cases) {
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
        mp::nn::Network net(c.spec);
        const Frames x = noise(T, D, rng);
        double t0 = now();
        int reps = 0;
        while (now() - t0 < 1.0 || reps < 3) net.forward(x), ++reps;
        const double offline = (now() - t0) / reps / T * 1e6;
        mp::nn::StreamingNetwork s(net);
        Eigen::VectorXf out(O);
        t0 = now();
        long frames = 0;
        while (now() - t0 < 1.0) {
            for (Eigen::Index n = 0; n < T; ++n) s.push(x.row(n).data(), out.data());
            s.reset();
            frames += T;
        }
        const double stream = (now() - t0) / double(frames) * 1e6;
        std::printf("%-20s %10lld %9lld | %10.0f %10.0f     | %8.2f %8.2f\n", c.name, (long long)net.multiplyAdds(),
                    (long long)net.parameterCount(), fps[0], fps[1], offline, stream);
    }
    return 0;
}

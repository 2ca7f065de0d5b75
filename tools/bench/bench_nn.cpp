// Cost of the portable encoder forward (src/nn) per 10 ms frame, offline (a
// whole 3 s sequence at once) and streaming (one frame per push), for the
// TCN and MLP sizes the encoder uses: 40 log-mel channels in, 16 out. Builds
// natively (build/native/tools/bench/bench_nn) and as WebAssembly
// (tools/bench/wasm; `node --no-experimental-fetch build/bench-wasm/bench_nn.cjs`).
#include <chrono>
#include <cstdio>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "bench_networks.hpp"
#include "nn/streaming.hpp"

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

}  // namespace

int main() {
#if defined(__GLIBC__)
    // As trainSgplvm does: otherwise glibc returns each forward's temporaries
    // (T x channels, beyond its mmap threshold) to the OS and the next forward
    // pays the page faults again, doubling the offline figure.
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
    using mp::nn::Frames;
    const int D = 40, O = 16, T = 300;
    std::printf("%-20s %10s %9s %14s %14s\n", "network", "MACs/frame", "params", "offline us/fr", "stream us/fr");
    for (const auto& c : mp::bench::benchNetworks(D, O)) {
        mp::nn::Network net(c.spec);
        // Weights do not change the cost; small ones keep the activations finite.
        for (int i = 0; i < net.convCount(); ++i) net.conv(i).weights.setConstant(0.01f);
        const Frames x = Frames::Constant(T, D, 0.5f);
        double t0 = now();
        int reps = 0;
        while (now() - t0 < 1.0 || reps < 3) net.forward(x), ++reps;
        const double offline = (now() - t0) / reps / T * 1e6;
        mp::nn::StreamingNetwork s(net);
        Eigen::VectorXf out(O);
        long frames = 0;
        t0 = now();
        while (now() - t0 < 1.0) {
            for (Eigen::Index n = 0; n < T; ++n) s.push(x.row(n).data(), out.data());
            s.reset();
            frames += T;
        }
        const double stream = (now() - t0) / double(frames) * 1e6;
        std::printf("%-20s %10lld %9lld %14.2f %14.2f\n", c.name, (long long)net.multiplyAdds(),
                    (long long)net.parameterCount(), offline, stream);
    }
    return 0;
}

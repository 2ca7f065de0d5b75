#pragma once
// The encoder networks the benchmarks time (bench_nn: the forward, bench_learn:
// training): the TCN at two widths and the window MLP, 40 log-mel channels in.
#include <vector>

#include "nn/spec.hpp"

namespace mp::bench {

struct BenchNetwork {
    const char* name;
    nn::Spec spec;
};

inline std::vector<BenchNetwork> benchNetworks(int inputs, int outputs) {
    return {{"tcn C=64 B=5 F=4", nn::tcnSpec(inputs, 64, 5, outputs, 3, 4)},
            {"tcn C=128 B=5 F=4", nn::tcnSpec(inputs, 128, 5, outputs, 3, 4)},
            {"mlp 2x256 P=12 F=8", nn::mlpSpec(inputs, 12, 8, {256, 256}, outputs)}};
}

}  // namespace mp::bench

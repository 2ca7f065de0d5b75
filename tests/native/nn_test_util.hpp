#pragma once
// Random weights for nn::Network tests: weights ~ N(0, 1 / fan-in), biases
// ~ N(0, 0.1^2), so activations stay O(1) through any depth.
#include <cmath>
#include <cstdint>
#include <random>

#include "nn/network.hpp"

namespace mp::test {

inline void randomise(nn::Network& net, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> n(0, 1);
    for (int i = 0; i < net.convCount(); ++i) {
        auto& c = net.conv(i);
        const float s = 1.f / std::sqrt(float(c.weights.cols()));
        for (Eigen::Index k = 0; k < c.weights.size(); ++k) c.weights.data()[k] = s * n(rng);
        for (Eigen::Index k = 0; k < c.bias.size(); ++k) c.bias[k] = 0.1f * n(rng);
    }
}

}  // namespace mp::test

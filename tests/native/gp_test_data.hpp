#pragma once
// Synthetic two-view sequences with a known latent, shared by the GP tests.
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "common/random.hpp"
#include "gp/types.hpp"

namespace mp::test {

// Two views of a figure-of-eight latent trajectory s_t, each sequence with
// its own phase and speed: audio y = tanh(A s + a) (6-D), visual z = a
// quadratic map of s (4-D), both with a little noise.
struct Synthetic {
    std::vector<Eigen::MatrixXf> audio, visual;
};

inline Synthetic makeSynthetic(int numSeqs, int length, uint64_t seed) {
    mp::Rng rng(seed);
    mp::Rng fixedMaps(12345);  // the same observation maps for every call
    gp::Mat A(6, 2), a(1, 6), B(4, 4);
    for (int i = 0; i < A.size(); ++i) A.data()[i] = 1.2 * fixedMaps.normal();
    for (int i = 0; i < a.size(); ++i) a.data()[i] = 0.3 * fixedMaps.normal();
    for (int i = 0; i < B.size(); ++i) B.data()[i] = fixedMaps.normal();
    Synthetic s;
    for (int n = 0; n < numSeqs; ++n) {
        const double phase = 6.283 * rng.uniform(), speed = 0.08 + 0.08 * rng.uniform();
        Eigen::MatrixXf y(length, 6), z(length, 4);
        for (int t = 0; t < length; ++t) {
            const double th = phase + speed * t;
            const Eigen::RowVector2d st(std::cos(th), std::sin(2.0 * th));
            Eigen::RowVectorXd yt = ((st * A.transpose()) + a).array().tanh();
            Eigen::RowVector4d feats(st[0], st[1], st[0] * st[1], st[0] * st[0]);
            Eigen::RowVectorXd zt = feats * B;
            for (int k = 0; k < 6; ++k) yt[k] += 0.03 * rng.normal();
            for (int k = 0; k < 4; ++k) zt[k] += 0.02 * rng.normal();
            y.row(t) = yt.cast<float>();
            z.row(t) = zt.cast<float>();
        }
        s.audio.push_back(y);
        s.visual.push_back(z);
    }
    return s;
}

}  // namespace mp::test

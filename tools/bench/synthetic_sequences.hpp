#pragma once
// Random two-view training sequences for the GP benchmarks: what they time
// does not depend on the values, only on the frames and dimensions.
#include <algorithm>
#include <vector>

#include <Eigen/Core>

#include "common/random.hpp"

struct SyntheticSequences {
    std::vector<Eigen::MatrixXf> audio, visual;
};

inline SyntheticSequences syntheticSequences(int frames, int seqLen, int audioDim, int visualDim, uint64_t seed = 1) {
    mp::Rng rng(seed);
    SyntheticSequences s;
    for (int done = 0; done < frames; done += seqLen) {
        const int T = std::min(seqLen, frames - done);
        Eigen::MatrixXf y(T, audioDim), z(T, visualDim);
        for (int i = 0; i < y.size(); ++i) y.data()[i] = static_cast<float>(rng.normal());
        for (int i = 0; i < z.size(); ++i) z.data()[i] = static_cast<float>(rng.normal());
        s.audio.push_back(y);
        s.visual.push_back(z);
    }
    return s;
}

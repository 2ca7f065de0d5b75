#pragma once
// The audio half of synthesis, shared by offline and streaming use: PCM at any
// rate -> MFCC at 25 Hz (the model's configuration) -> causal running CMVN.
// Training normalises its clips with the same running normaliser, reset per
// clip, so features mean the same thing live as they did in training.
#include <vector>

#include <Eigen/Core>

#include "audio/mfcc.hpp"
#include "audio/normalize.hpp"

namespace mp::synth {

class AudioFrontEnd {
public:
    AudioFrontEnd(const audio::MfccConfig& mfcc, const audio::RunningCmvnParams& cmvn, double inputRate);

    // Appends every completed, normalised frame (dim() floats each) to `out`.
    void push(const float* pcm, size_t n, std::vector<float>& out);
    void finish(std::vector<float>& out);

    int dim() const { return extractor_.dim(); }

private:
    void normalizeNew(std::vector<float>& out, size_t from);
    audio::MfccExtractor extractor_;
    audio::RunningCmvn cmvn_;
};

// Normalised features of a whole recording (frames x dim).
Eigen::MatrixXf normalizedFeatures(const audio::MfccConfig& mfcc, const audio::RunningCmvnParams& cmvn,
                                   const float* pcm, size_t n, double inputRate);

// The same running normalisation applied to raw MFCC frames already computed
// (training reads raw features from the corpus).
Eigen::MatrixXf normalizeRaw(const Eigen::MatrixXf& raw, const audio::RunningCmvnParams& cmvn);

}  // namespace mp::synth

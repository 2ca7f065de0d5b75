#pragma once
// The audio half of synthesis, one code path for training, the CLI and the
// browser: PCM at any rate -> every 10 ms one frame of the encoder's input,
// the log-mel filterbank normalised live. Without VTLN a running CMVN from
// the training speaker's prior normalises it; with VTLN every candidate warp
// has such a normaliser and the online estimator (audio/vtln.hpp) picks the
// warp as speech arrives. Training normalises its clips the same way, clip by
// clip from the prior, so features mean the same thing live as in training.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "audio/mfcc.hpp"
#include "audio/normalize.hpp"
#include "audio/vtln.hpp"

namespace mp::io {
class Container;
}

namespace mp::synth {

struct FrontEndConfig {
    audio::MfccConfig fbank;               // the log-mel filterbank (warp 1)
    audio::RunningCmvnParams cmvn;         // normalises it without VTLN
    std::optional<audio::VtlnModel> vtln;  // with: normalises it, choosing the warp

    int dim() const { return fbank.dim(); }
    double frameSeconds() const { return fbank.vectorPeriodSeconds(); }
    void validate() const;  // throws std::invalid_argument naming the part
    // Under `prefix`: fbank/..., cmvn/..., and vtln/... when present.
    void save(io::Container& c, const std::string& prefix) const;
    static FrontEndConfig load(const io::Container& c, const std::string& prefix);
};

class FrontEnd {
public:
    FrontEnd(const FrontEndConfig& config, double inputRate);

    // Appends every completed, normalised frame (dim() floats each) to `out`.
    void push(const float* pcm, size_t n, std::vector<float>& out);
    void finish(std::vector<float>& out);

    int dim() const { return config_.dim(); }
    double warp() const { return vtln_ ? vtln_->warp() : 1.0; }  // the VTLN warp in force

private:
    void normalizeNew(std::vector<float>& out, size_t from);

    FrontEndConfig config_;
    audio::MfccExtractor extractor_;
    std::optional<audio::RunningCmvn> cmvn_;
    std::optional<audio::OnlineVtln> vtln_;
    std::vector<float> raw_;  // one push's frames before normalisation (all warps)
};

// Normalised features of a whole recording (frames x dim), through FrontEnd.
Eigen::MatrixXf frontEndFeatures(const FrontEndConfig& config, const float* pcm, size_t n, double inputRate);

// Raw log-mel frames (e.g. at a training warp) normalised as FrontEnd does
// without VTLN: one running CMVN from the prior through the clip.
Eigen::MatrixXf normalizeRaw(const Eigen::MatrixXf& raw, const audio::RunningCmvnParams& cmvn);

}  // namespace mp::synth

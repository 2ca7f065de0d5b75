#pragma once
// Cepstral mean and variance normalisation (CMVN).
//
// Per utterance (training): each coefficient of a whole utterance is shifted
// and scaled to zero mean and unit variance.
//
// Running (live microphone, unseen speakers): causal, one frame at a time.
// The statistics start from a prior (e.g. the training corpus's global mean
// and variance) that counts as `priorFrames` observed frames, and every frame
// then enters with weight 1 while all earlier weight decays by
// exp(-1 / timeConstantFrames). So at the start the prior dominates (the first
// frame moves the mean by 1/(priorFrames+1) of its deviation); after about
// priorFrames frames the speaker's own frames weigh as much as the prior; in
// the long run the prior has decayed away and the statistics are an
// exponentially weighted window of about timeConstantFrames frames. Each
// frame is normalised with the statistics that include it.
// Defaults (at 25 Hz): prior worth 2 s, time constant 4 s.
#include <Eigen/Core>
#include <string>

namespace mp::io {
class Container;
}

namespace mp::audio {

constexpr float kCmvnVarianceFloor = 1e-6f;  // keeps constant coefficients finite

// Column-wise mean and (population) variance of frames x dim features.
struct CmvnStats {
    Eigen::VectorXf mean, var;
    static CmvnStats of(const Eigen::MatrixXf& features);  // throws if no frames
};

// In place: (x - mean) / sqrt(var + floor), column by column, with the
// utterance's own statistics.
void normalizeUtterance(Eigen::MatrixXf& features);

struct RunningCmvnParams {
    static constexpr int kMaxDim = 4096;  // coefficients of a loaded prior
    CmvnStats prior;
    float priorFrames = 50.0f;
    float timeConstantFrames = 100.0f;

    int dim() const { return static_cast<int>(prior.mean.size()); }
    void validate() const;  // throws std::invalid_argument naming the problem
    // Stored as `<prefix>/prior_mean`, `<prefix>/prior_var` arrays and metadata.
    void save(io::Container& c, const std::string& prefix) const;
    static RunningCmvnParams load(const io::Container& c, const std::string& prefix);
};

class RunningCmvn {
public:
    explicit RunningCmvn(const RunningCmvnParams& params);

    // Updates the statistics with `frame` (dim() floats) and normalises it in
    // place. Does not allocate.
    void apply(float* frame);
    void reset();  // back to the prior (e.g. a new speaker)

    int dim() const { return static_cast<int>(params_.prior.mean.size()); }
    const Eigen::VectorXf& mean() const { return mean_; }
    const Eigen::VectorXf& var() const { return var_; }
    float weight() const { return weight_; }  // current total weight, prior included

private:
    RunningCmvnParams params_;
    float decay_;
    Eigen::VectorXf mean_, var_;
    float weight_ = 0.0f;
};

}  // namespace mp::audio

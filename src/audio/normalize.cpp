#include "audio/normalize.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "audio/meta_number.hpp"
#include "io/checked.hpp"

namespace mp::audio {

CmvnStats CmvnStats::of(const Eigen::MatrixXf& features) {
    if (features.rows() == 0) throw std::invalid_argument("CMVN statistics of an utterance with no frames");
    CmvnStats s;
    const Eigen::MatrixXd f = features.cast<double>();
    const Eigen::VectorXd mean = f.colwise().mean().transpose();
    s.mean = mean.cast<float>();
    s.var = ((f.rowwise() - mean.transpose()).array().square().colwise().mean()).transpose().cast<float>();
    return s;
}

void normalizeUtterance(Eigen::MatrixXf& features) {
    const CmvnStats s = CmvnStats::of(features);
    const Eigen::RowVectorXf scale = (s.var.array() + kCmvnVarianceFloor).rsqrt().transpose();
    features = (features.rowwise() - s.mean.transpose()).array().rowwise() * scale.array();
}

void RunningCmvnParams::validate() const {
    if (prior.mean.size() == 0 || prior.mean.size() != prior.var.size())
        throw std::invalid_argument("RunningCmvnParams: prior mean and variance must be non-empty and the same size");
    if (!prior.mean.allFinite() || !prior.var.allFinite() || (prior.var.array() < 0.0f).any())
        throw std::invalid_argument("RunningCmvnParams: prior statistics must be finite with variance >= 0");
    if (!(priorFrames > 0.0f) || !(timeConstantFrames > 0.0f) || !std::isfinite(priorFrames) ||
        !std::isfinite(timeConstantFrames))
        throw std::invalid_argument("RunningCmvnParams: priorFrames and timeConstantFrames must be positive");
}

void RunningCmvnParams::save(io::Container& c, const std::string& prefix) const {
    c.putVector(prefix + "/prior_mean", prior.mean);
    c.putVector(prefix + "/prior_var", prior.var);
    c.setMeta(prefix + "/prior_frames", exactNumberText(priorFrames));
    c.setMeta(prefix + "/time_constant_frames", exactNumberText(timeConstantFrames));
}

RunningCmvnParams RunningCmvnParams::load(const io::Container& c, const std::string& prefix) {
    const io::Fields f(c, prefix + "/");
    RunningCmvnParams p;
    p.prior.mean = f.vector("prior_mean", io::Extent::between(1, kMaxDim));
    p.prior.var = f.vector("prior_var", io::Extent::exactly(p.prior.mean.size(), "the length of 'prior_mean'"));
    p.priorFrames = static_cast<float>(f.real("prior_frames", 1e-6, 1e9));
    p.timeConstantFrames = static_cast<float>(f.real("time_constant_frames", 1e-6, 1e9));
    try {
        p.validate();
    } catch (const std::invalid_argument& e) {
        throw io::FormatError(prefix + ": " + e.what());
    }
    return p;
}

RunningCmvn::RunningCmvn(const RunningCmvnParams& params)
    : params_(params), decay_(std::exp(-1.0f / params.timeConstantFrames)) {
    params_.validate();
    reset();
}

void RunningCmvn::reset() {
    mean_ = params_.prior.mean;
    var_ = params_.prior.var;
    weight_ = params_.priorFrames;
}

// Weighted Welford update: old weight w' = decay * w, new weight W = w' + 1,
//   mean += (x - mean) / W
//   var   = (w' * var + (w' / W) * (x - mean_old)^2) / W
void RunningCmvn::apply(float* frame) {
    const float old = decay_ * weight_;
    weight_ = old + 1.0f;
    const float inv = 1.0f / weight_;
    for (int k = 0; k < dim(); ++k) {
        const float d = frame[k] - mean_[k];
        mean_[k] += d * inv;
        var_[k] = (old * var_[k] + old * inv * d * d) * inv;
        frame[k] = (frame[k] - mean_[k]) / std::sqrt(var_[k] + kCmvnVarianceFloor);
    }
}

}  // namespace mp::audio

#include "synth/front_end.hpp"

namespace mp::synth {

AudioFrontEnd::AudioFrontEnd(const audio::MfccConfig& mfcc, const audio::RunningCmvnParams& cmvn, double inputRate)
    : extractor_(mfcc, inputRate), cmvn_(cmvn) {
    if (cmvn_.dim() != extractor_.dim())
        throw std::invalid_argument("normaliser has " + std::to_string(cmvn_.dim()) + " coefficients, MFCC " +
                                    std::to_string(extractor_.dim()));
}

void AudioFrontEnd::normalizeNew(std::vector<float>& out, size_t from) {
    const size_t d = static_cast<size_t>(dim());
    for (size_t i = from; i + d <= out.size(); i += d) cmvn_.apply(out.data() + i);
}

void AudioFrontEnd::push(const float* pcm, size_t n, std::vector<float>& out) {
    const size_t from = out.size();
    extractor_.push(pcm, n, out);
    normalizeNew(out, from);
}

void AudioFrontEnd::finish(std::vector<float>& out) {
    const size_t from = out.size();
    extractor_.finish(out);
    normalizeNew(out, from);
}

namespace {

Eigen::MatrixXf toMatrix(const std::vector<float>& flat, int dim) {
    const Eigen::Index rows = static_cast<Eigen::Index>(flat.size() / dim);
    return Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(flat.data(), rows,
                                                                                                   dim);
}

}  // namespace

Eigen::MatrixXf normalizedFeatures(const audio::MfccConfig& mfcc, const audio::RunningCmvnParams& cmvn,
                                   const float* pcm, size_t n, double inputRate) {
    AudioFrontEnd fe(mfcc, cmvn, inputRate);
    std::vector<float> flat;
    fe.push(pcm, n, flat);
    fe.finish(flat);
    return toMatrix(flat, fe.dim());
}

Eigen::MatrixXf normalizeRaw(const Eigen::MatrixXf& raw, const audio::RunningCmvnParams& cmvn) {
    audio::RunningCmvn norm(cmvn);
    if (norm.dim() != raw.cols())
        throw std::invalid_argument("normaliser has " + std::to_string(norm.dim()) + " coefficients, features " +
                                    std::to_string(raw.cols()));
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = raw;
    for (Eigen::Index t = 0; t < rows.rows(); ++t) norm.apply(rows.row(t).data());
    return rows;
}

}  // namespace mp::synth

#include "synth/front_end.hpp"

#include <stdexcept>

#include "io/container.hpp"

namespace mp::synth {

namespace {

std::vector<double> warpsOf(const FrontEndConfig& c) {
    return c.vtln ? c.vtln->params.warps : std::vector<double>{1.0};
}

const FrontEndConfig& validated(const FrontEndConfig& c) {
    c.validate();
    return c;
}

}  // namespace

void FrontEndConfig::validate() const {
    fbank.validate();
    if (fbank.output != audio::FeatureOutput::LogMel)
        throw std::invalid_argument("front end: the filterbank must output log-mel energies");
    cmvn.validate();
    if (cmvn.dim() != dim())
        throw std::invalid_argument("front end: the normaliser has " + std::to_string(cmvn.dim()) +
                                    " coefficients, the filterbank " + std::to_string(dim()));
    if (vtln) {
        vtln->validate();
        if (vtln->dim() != dim())
            throw std::invalid_argument("front end: the VTLN model has " + std::to_string(vtln->dim()) +
                                        " coefficients, the filterbank " + std::to_string(dim()));
    }
}

void FrontEndConfig::save(io::Container& c, const std::string& prefix) const {
    fbank.save(c, prefix + "fbank");
    cmvn.save(c, prefix + "cmvn");
    if (vtln) vtln->save(c, prefix + "vtln");
}

FrontEndConfig FrontEndConfig::load(const io::Container& c, const std::string& prefix) {
    FrontEndConfig f;
    f.fbank = audio::MfccConfig::load(c, prefix + "fbank");
    f.cmvn = audio::RunningCmvnParams::load(c, prefix + "cmvn");
    if (c.hasMeta(prefix + "vtln/warps")) f.vtln = audio::VtlnModel::load(c, prefix + "vtln");
    try {
        f.validate();
    } catch (const std::invalid_argument& e) {
        throw io::FormatError(e.what());
    }
    return f;
}

FrontEnd::FrontEnd(const FrontEndConfig& config, double inputRate)
    : config_(validated(config)), extractor_(config.fbank, inputRate, warpsOf(config)) {
    if (config_.vtln)
        vtln_.emplace(*config_.vtln);
    else
        cmvn_.emplace(config_.cmvn);
    raw_.reserve(64 * static_cast<size_t>(extractor_.numWarps() * dim()));
}

void FrontEnd::normalizeNew(std::vector<float>& out, size_t from) {
    const size_t d = static_cast<size_t>(dim()), stride = d * static_cast<size_t>(extractor_.numWarps());
    if (cmvn_) {
        for (size_t i = from; i + d <= out.size(); i += d) cmvn_->apply(out.data() + i);
        return;
    }
    // VTLN: the frames came out as all warps' candidates; each becomes one normalised vector.
    raw_.assign(out.begin() + static_cast<std::ptrdiff_t>(from), out.end());
    out.resize(from + raw_.size() / stride * d);
    for (size_t i = 0, o = from; i + stride <= raw_.size(); i += stride, o += d) vtln_->push(raw_.data() + i, out.data() + o);
}

void FrontEnd::push(const float* pcm, size_t n, std::vector<float>& out) {
    const size_t from = out.size();
    extractor_.push(pcm, n, out);
    normalizeNew(out, from);
}

void FrontEnd::finish(std::vector<float>& out) {
    const size_t from = out.size();
    extractor_.finish(out);
    normalizeNew(out, from);
}

namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Eigen::MatrixXf toMatrix(const std::vector<float>& flat, int dim) {
    return Eigen::Map<const RowMajor>(flat.data(), static_cast<Eigen::Index>(flat.size() / dim), dim);
}

}  // namespace

Eigen::MatrixXf frontEndFeatures(const FrontEndConfig& config, const float* pcm, size_t n, double inputRate) {
    FrontEnd fe(config, inputRate);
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
    RowMajor rows = raw;
    for (Eigen::Index t = 0; t < rows.rows(); ++t) norm.apply(rows.row(t).data());
    return rows;
}

}  // namespace mp::synth

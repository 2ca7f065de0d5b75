#include "audio/vtln.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "audio/meta_number.hpp"
#include "common/text.hpp"
#include "io/checked.hpp"
#include "io/container.hpp"

namespace mp::audio {
namespace {

constexpr size_t kMaxWarps = 64;

void require(bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("VtlnParams: " + what);
}

std::vector<double> parseWarps(const std::string& key, const std::string& text) {
    const std::vector<std::string> fields = splitTrimmed(text, ',');
    if (fields.empty() || fields.size() > kMaxWarps)
        throw io::FormatError(key + ": " + std::to_string(fields.size()) + " warps, expected 1.." +
                              std::to_string(kMaxWarps));
    std::vector<double> warps;
    for (const std::string& f : fields) {
        char* end = nullptr;
        const double w = std::strtod(f.c_str(), &end);
        if (end == f.c_str() || *end) throw io::FormatError(key + ": '" + f + "' is not a number");
        warps.push_back(w);
    }
    return warps;
}

}  // namespace

// ---- VtlnParams, VtlnModel -------------------------------------------------

void VtlnParams::validate() const {
    require(!warps.empty() && warps.size() <= kMaxWarps, "warps: 1.." + std::to_string(kMaxWarps) + " expected");
    for (size_t k = 0; k < warps.size(); ++k) {
        require(std::isfinite(warps[k]) && warps[k] >= 0.5 && warps[k] <= 2.0, "warps: each must be in [0.5, 2]");
        require(k == 0 || warps[k] > warps[k - 1], "warps: must be strictly ascending");
    }
    unitIndex();
    gate.validate();
    require(std::isfinite(forgetFrames) && forgetFrames > 0.0f, "forgetFrames must be positive");
    require(warmupFrames >= 0, "warmupFrames must be >= 0");
    require(std::isfinite(priorPerFrame) && priorPerFrame >= 0.0f, "priorPerFrame must be >= 0");
    require(std::isfinite(hysteresis) && hysteresis >= 0.0f, "hysteresis must be >= 0");
}

int VtlnParams::unitIndex() const {
    for (size_t k = 0; k < warps.size(); ++k)
        if (warps[k] == 1.0) return static_cast<int>(k);
    throw std::invalid_argument("VtlnParams: warps must include 1.0 (the warp before any decision)");
}

void VtlnModel::validate() const {
    params.validate();
    cmvn.validate();
    if (cmvn.prior.mean.size() != reference.dim())
        throw std::invalid_argument("VtlnModel: cmvn prior of dimension " + std::to_string(cmvn.prior.mean.size()) +
                                    " but reference GMM of dimension " + std::to_string(reference.dim()));
}

void VtlnModel::save(io::Container& c, const std::string& prefix) const {
    std::string warps;
    for (double w : params.warps) warps += (warps.empty() ? "" : ",") + exactNumberText(w);
    c.setMeta(prefix + "/warps", warps);
    params.gate.save(c, prefix + "/gate");
    c.setMeta(prefix + "/forget_frames", exactNumberText(params.forgetFrames));
    c.setMeta(prefix + "/warmup_frames", exactNumberText(params.warmupFrames));
    c.setMeta(prefix + "/prior_per_frame", exactNumberText(params.priorPerFrame));
    c.setMeta(prefix + "/hysteresis", exactNumberText(params.hysteresis));
    cmvn.save(c, prefix + "/cmvn");
    reference.save(c, prefix + "/gmm");
}

VtlnModel VtlnModel::load(const io::Container& c, const std::string& prefix) {
    // Ranges here (no file value reaches a cast unchecked), the relations in validate().
    const io::Fields f(c, prefix + "/");
    VtlnParams p;
    p.warps = parseWarps(f.full("warps"), f.text("warps"));
    p.gate = SpeechGateParams::load(c, prefix + "/gate");
    p.forgetFrames = static_cast<float>(f.real("forget_frames", 0.0, 1e9));
    p.warmupFrames = static_cast<int>(f.integer("warmup_frames", 0, 1000000));
    p.priorPerFrame = static_cast<float>(f.real("prior_per_frame", 0.0, 1e6));
    p.hysteresis = static_cast<float>(f.real("hysteresis", 0.0, 1e6));
    VtlnModel m{p, RunningCmvnParams::load(c, prefix + "/cmvn"), stats::DiagonalGmm::load(c, prefix + "/gmm")};
    try {
        m.validate();
    } catch (const std::invalid_argument& e) {
        throw io::FormatError(prefix + ": " + e.what());
    }
    return m;
}

// ---- Training ----------------------------------------------------------------

VtlnModel trainVtln(const std::vector<Eigen::MatrixXf>& clips, const VtlnTraining& t) {
    t.params.validate();
    if (clips.empty()) throw std::invalid_argument("trainVtln: no clips");
    const Eigen::Index d = clips.front().cols();
    Eigen::Index frames = 0;
    for (const Eigen::MatrixXf& clip : clips) {
        if (clip.cols() != d || d == 0) throw std::invalid_argument("trainVtln: clips of different dimensions");
        frames += clip.rows();
    }
    Eigen::MatrixXf all(frames, d);
    Eigen::Index at = 0;
    for (const Eigen::MatrixXf& clip : clips) {
        all.middleRows(at, clip.rows()) = clip;
        at += clip.rows();
    }
    RunningCmvnParams cmvn;
    cmvn.prior = CmvnStats::of(all);
    cmvn.priorFrames = t.cmvnPriorFrames;
    cmvn.timeConstantFrames = t.cmvnTimeConstantFrames;

    RunningCmvn normalizer(cmvn);
    SpeechGate gate(t.params.gate);
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> speech(frames, d);
    Eigen::Index kept = 0;
    for (const Eigen::MatrixXf& clip : clips) {
        gate.reset();
        for (Eigen::Index i = 0; i < clip.rows(); ++i) {
            Eigen::RowVectorXf x = clip.row(i);
            const bool isSpeech = gate.push(SpeechGate::levelDb(x.data(), static_cast<int>(d)));
            normalizer.apply(x.data());
            if (isSpeech) speech.row(kept++) = x;
        }
    }
    return VtlnModel{t.params, cmvn, stats::DiagonalGmm::fit(speech.topRows(kept), t.gmm)};
}

// ---- OnlineVtln --------------------------------------------------------------

namespace {
VtlnModel validated(VtlnModel m) {
    m.validate();
    return m;
}
}  // namespace

OnlineVtln::OnlineVtln(VtlnModel model)
    : model_(validated(std::move(model))),
      cmvn_(model_.params.warps.size(), RunningCmvn(model_.cmvn)),
      gate_(model_.params.gate),
      normalized_(model_.params.warps.size() * static_cast<size_t>(model_.dim())),
      sum_(model_.params.warps.size()),
      penalty_(model_.params.warps.size()),
      lambda_(std::exp(-1.0 / model_.params.forgetFrames)),
      current_(model_.params.unitIndex()) {
    for (size_t k = 0; k < penalty_.size(); ++k)
        penalty_[k] = model_.params.priorPerFrame * std::abs(std::log(model_.params.warps[k]));
    reset();
}

void OnlineVtln::reset() {
    for (RunningCmvn& c : cmvn_) c.reset();
    gate_.reset();
    std::fill(sum_.begin(), sum_.end(), 0.0);
    weight_ = 0.0;
    speechFrames_ = 0;
    current_ = model_.params.unitIndex();
}

bool OnlineVtln::decided() const { return speechFrames_ >= model_.params.warmupFrames && speechFrames_ > 0; }

double OnlineVtln::meanLogLikelihood(int k) const {
    return weight_ > 0.0 ? sum_[static_cast<size_t>(k)] / weight_ : std::numeric_limits<double>::quiet_NaN();
}

double OnlineVtln::score(int k) const { return sum_[static_cast<size_t>(k)] / weight_ - penalty_[static_cast<size_t>(k)]; }

double OnlineVtln::push(const float* candidates, float* out) {
    const int d = dim(), k = numWarps();
    const float* unit = candidates + static_cast<size_t>(model_.params.unitIndex()) * d;
    const bool isSpeech = gate_.push(SpeechGate::levelDb(unit, d));
    std::copy(candidates, candidates + normalized_.size(), normalized_.begin());
    for (int j = 0; j < k; ++j) cmvn_[static_cast<size_t>(j)].apply(&normalized_[static_cast<size_t>(j) * d]);
    if (isSpeech) {
        weight_ = lambda_ * weight_ + 1.0;
        for (int j = 0; j < k; ++j)
            sum_[static_cast<size_t>(j)] =
                lambda_ * sum_[static_cast<size_t>(j)] + model_.reference.logLikelihood(&normalized_[static_cast<size_t>(j) * d]);
        ++speechFrames_;
        if (decided()) {
            int best = current_;
            for (int j = 0; j < k; ++j)
                if (score(j) > score(best)) best = j;
            if (score(best) > score(current_) + model_.params.hysteresis) current_ = best;
        }
    }
    const float* chosen = &normalized_[static_cast<size_t>(current_) * d];
    std::copy(chosen, chosen + d, out);
    return warp();
}

VtlnResult normalizeWithVtln(const VtlnModel& model, const std::vector<Eigen::MatrixXf>& candidates) {
    OnlineVtln vtln(model);
    const size_t k = static_cast<size_t>(vtln.numWarps());
    const int d = vtln.dim();
    if (candidates.size() != k) throw std::invalid_argument("normalizeWithVtln: one matrix per warp expected");
    const Eigen::Index frames = candidates.front().rows();
    for (const Eigen::MatrixXf& c : candidates)
        if (c.rows() != frames || c.cols() != d)
            throw std::invalid_argument("normalizeWithVtln: candidates of different shapes or the wrong dimension");
    VtlnResult r;
    r.features.resize(frames, d);
    r.warps.resize(static_cast<size_t>(frames));
    std::vector<float> frame(k * d);
    Eigen::RowVectorXf out(d);
    for (Eigen::Index t = 0; t < frames; ++t) {
        for (size_t j = 0; j < k; ++j)
            Eigen::Map<Eigen::RowVectorXf>(&frame[j * d], d) = candidates[j].row(t);
        r.warps[static_cast<size_t>(t)] = vtln.push(frame.data(), out.data());
        r.features.row(t) = out;
    }
    return r;
}

}  // namespace mp::audio

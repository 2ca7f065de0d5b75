#include "aam/mouth_interior.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "aam/model.hpp"
#include "stats/kmeans.hpp"

namespace mp::aam {

namespace {

constexpr int kLandmarks = 68;
constexpr int kLeftCorner = 48, kRightCorner = 54;  // the outer lips' corners

// The canonical open mouth: the inner lips' corners (60, 64) at mid-height,
// the upper lip's three points (61-63) along the top, the lower's (65-67)
// along the bottom, a pixel in from the raster's edge.
PiecewiseAffineWarp makeCanonicalWarp() {
    constexpr float W = MouthInterior::kWidth - 1, H = MouthInterior::kHeight - 1, m = 1;
    const float xs[] = {m, 0.27f * W, 0.5f * W, 0.73f * W, W - m, 0.73f * W, 0.5f * W, 0.27f * W};
    const float ys[] = {0.5f * H, m, m, m, 0.5f * H, H - m, H - m, H - m};
    Shape s(2 * MouthInterior::kInnerPoints);
    for (int i = 0; i < MouthInterior::kInnerPoints; ++i) s[2 * i] = xs[i], s[2 * i + 1] = ys[i];
    // Between the lips, left to right: corner, upper and lower pairs, corner.
    std::vector<Triangle> t{{0, 1, 7}, {1, 2, 6}, {1, 6, 7}, {2, 3, 5}, {2, 5, 6}, {3, 4, 5}};
    return PiecewiseAffineWarp(s, std::move(t), MouthInterior::kWidth, MouthInterior::kHeight);
}

void requireLandmarks(const Shape& landmarks, const char* what) {
    if (landmarks.size() != 2 * kLandmarks)
        throw std::invalid_argument(std::string(what) + ": expected 68 landmarks, got " +
                                    std::to_string(landmarks.size() / 2));
}

}  // namespace

const PiecewiseAffineWarp& MouthInterior::canonicalWarp() {
    static const PiecewiseAffineWarp warp = makeCanonicalWarp();
    return warp;
}

MouthInterior::MouthInterior(std::vector<uint8_t> exemplars, Eigen::MatrixXf keys, float keyScale, float gain)
    : exemplars_(std::move(exemplars)), keys_(std::move(keys)), keyScale_(keyScale), gain_(gain) {
    if (keys_.rows() < 1 || keys_.rows() > kMaxExemplars || keys_.cols() != kKeySize)
        throw std::invalid_argument("MouthInterior: keys must be 1.." + std::to_string(kMaxExemplars) + " x " +
                                    std::to_string(kKeySize));
    if (exemplars_.size() != size_t(keys_.rows()) * size_t(warp_.textureSize()))
        throw std::invalid_argument("MouthInterior: " + std::to_string(exemplars_.size()) +
                                    " exemplar bytes for " + std::to_string(keys_.rows()) + " keys");
    if (!(keyScale_ > 0) || !(gain_ > 0) || !std::isfinite(keyScale_) || !std::isfinite(gain_))
        throw std::invalid_argument("MouthInterior: keyScale and gain must be positive");
}

MouthInterior MouthInterior::withGain(float gain) const { return MouthInterior(exemplars_, keys_, keyScale_, gain); }

Shape MouthInterior::innerLips(const Shape& landmarks) {
    requireLandmarks(landmarks, "MouthInterior::innerLips");
    return landmarks.segment(2 * kInnerFirst, kKeySize);
}

Eigen::VectorXf MouthInterior::key(const Shape& landmarks) {
    requireLandmarks(landmarks, "MouthInterior::key");
    const Eigen::Vector2f left(landmarks[2 * kLeftCorner], landmarks[2 * kLeftCorner + 1]);
    const Eigen::Vector2f right(landmarks[2 * kRightCorner], landmarks[2 * kRightCorner + 1]);
    const float width = (right - left).norm();
    Eigen::VectorXf k = Eigen::VectorXf::Zero(kKeySize);
    if (!(width > 1e-6f)) return k;
    const Eigen::Vector2f origin = 0.5f * (left + right), ux = (right - left) / width, uy(-ux.y(), ux.x());
    for (int i = 0; i < kInnerPoints; ++i) {
        const Eigen::Vector2f d =
            Eigen::Vector2f(landmarks[2 * (kInnerFirst + i)], landmarks[2 * (kInnerFirst + i) + 1]) - origin;
        k[2 * i] = d.dot(ux) / width;
        k[2 * i + 1] = d.dot(uy) / width;
    }
    return k;
}

MouthInterior::Sample MouthInterior::sample(const Image& frame, const Shape& landmarks, const Photometric& light) {
    const PiecewiseAffineWarp& w = canonicalWarp();
    Sample s{Eigen::VectorXf(w.textureSize()), key(landmarks)};
    w.sample(frame, innerLips(landmarks), s.texture.data());
    for (int i = 0; i < w.pixelCount(); ++i)
        for (int c = 0; c < 3; ++c) {
            float& v = s.texture[3 * i + c];
            v = (v - light.offset[size_t(c)]) / light.gain[size_t(c)];
        }
    return s;
}

void MouthInterior::choose(const Shape& landmarks, std::array<int, kBlend>& index,
                           std::array<float, kBlend>& weight) const {
    const Eigen::VectorXf k = key(landmarks);
    const Eigen::VectorXf d2 = (keys_.rowwise() - k.transpose()).rowwise().squaredNorm();
    std::vector<int> order(static_cast<size_t>(count()));
    std::iota(order.begin(), order.end(), 0);
    const int n = std::min(kBlend, count());
    std::partial_sort(order.begin(), order.begin() + n, order.end(), [&](int a, int b) {
        return d2[a] < d2[b] || (d2[a] == d2[b] && a < b);
    });
    float total = 0;
    for (int j = 0; j < kBlend; ++j) {
        index[size_t(j)] = j < n ? order[size_t(j)] : -1;
        // Relative to the nearest, so a key far from every exemplar still has weights.
        weight[size_t(j)] = j < n ? std::exp(-(d2[order[size_t(j)]] - d2[order[0]]) / (2 * keyScale_ * keyScale_)) : 0.f;
        total += weight[size_t(j)];
    }
    for (float& w : weight) w /= total;
}

void MouthInterior::texture(const Shape& landmarks, float* out) const {
    std::array<int, kBlend> index{};
    std::array<float, kBlend> weight{};
    choose(landmarks, index, weight);
    const int T = warp_.textureSize();
    std::fill(out, out + T, 0.f);
    for (int j = 0; j < kBlend; ++j) {
        if (index[size_t(j)] < 0) continue;
        const uint8_t* e = &exemplars_[size_t(index[size_t(j)]) * size_t(T)];
        const float w = gain_ * weight[size_t(j)];
        for (int i = 0; i < T; ++i) out[i] += w * float(e[i]);
    }
}

void MouthInterior::renderOver(const Shape& landmarks, const Photometric& light, Image& target) const {
    std::vector<float> t(size_t(warp_.textureSize()));
    texture(landmarks, t.data());
    applyPhotometric(light, t.data(), warp_.pixelCount());
    warp_.render(t.data(), innerLips(landmarks), target);
}

void MouthInterior::save(io::Container& c, const std::string& prefix) const {
    c.setMeta(prefix + "width", std::to_string(kWidth));
    c.setMeta(prefix + "height", std::to_string(kHeight));
    c.setMeta(prefix + "key_scale", std::to_string(keyScale_));
    c.setMeta(prefix + "gain", std::to_string(gain_));
    c.setMeta(prefix + "layout",
              "exemplars: normalised RGB over the canonical inner mouth's pixels (raster order); keys: the 8 "
              "inner-lip points in the mouth's frame, in mouth widths");
    c.put(prefix + "exemplars",
          io::Array{io::DType::U8, {uint64_t(count()), uint64_t(warp_.textureSize())}, exemplars_});
    c.putMatrix(prefix + "keys", keys_);
}

MouthInterior MouthInterior::load(const io::Fields& f) {
    using io::Extent;
    // The raster is this build's canonical mouth: a file made for another is refused, not resampled.
    if (f.integer("width", 1, 4096) != kWidth || f.integer("height", 1, 4096) != kHeight)
        f.fail("width", "is " + f.text("width") + "x" + f.text("height") + ", this build draws " +
                            std::to_string(kWidth) + "x" + std::to_string(kHeight));
    const float keyScale = float(f.real("key_scale", 1e-6, 1e3));
    const float gain = float(f.real("gain", 1e-3, 1e3));
    Eigen::MatrixXf keys =
        f.matrix("keys", Extent::between(1, kMaxExemplars), Extent::exactly(kKeySize, "2 x 8 points"));
    const io::Array& e =
        f.array("exemplars", {Extent::exactly(keys.rows(), "the keys"),
                              Extent::exactly(canonicalWarp().textureSize(), "3 x the mouth's pixels")});
    if (e.dtype != io::DType::U8) f.fail("exemplars", "is not u8 bytes");
    return MouthInterior(e.bytes, std::move(keys), keyScale, gain);
}

MouthInterior buildMouthInterior(const std::vector<MouthInterior::Sample>& samples, int count, uint64_t seed) {
    if (samples.size() < 2 || count < 2)
        throw std::invalid_argument("buildMouthInterior: needs at least 2 frames and 2 exemplars");
    const int K = std::min({count, int(samples.size()), MouthInterior::kMaxExemplars});
    const int T = MouthInterior::canonicalWarp().textureSize();
    Eigen::MatrixXd keys(Eigen::Index(samples.size()), MouthInterior::kKeySize);
    for (size_t i = 0; i < samples.size(); ++i) {
        if (samples[i].texture.size() != T || samples[i].key.size() != MouthInterior::kKeySize)
            throw std::invalid_argument("buildMouthInterior: sample " + std::to_string(i) + " has the wrong size");
        keys.row(Eigen::Index(i)) = samples[i].key.cast<double>().transpose();
    }
    const stats::KMeansResult km = stats::kmeans(keys, K, seed);
    std::vector<int> chosen;
    for (int k = 0; k < K; ++k) {
        int best = -1;
        double bestD = 0;
        for (size_t i = 0; i < samples.size(); ++i) {
            if (km.labels[i] != k) continue;
            const double d = (keys.row(Eigen::Index(i)) - km.centres.row(k)).squaredNorm();
            if (best < 0 || d < bestD) best = int(i), bestD = d;
        }
        if (best >= 0) chosen.push_back(best);
    }
    std::vector<uint8_t> exemplars;
    Eigen::MatrixXf chosenKeys(Eigen::Index(chosen.size()), MouthInterior::kKeySize);
    for (size_t j = 0; j < chosen.size(); ++j) {
        const MouthInterior::Sample& s = samples[size_t(chosen[j])];
        for (int i = 0; i < T; ++i) exemplars.push_back(uint8_t(std::clamp(std::lround(s.texture[i]), 0L, 255L)));
        chosenKeys.row(Eigen::Index(j)) = s.key.transpose();
    }
    std::vector<float> nearest;
    for (Eigen::Index a = 0; a < chosenKeys.rows(); ++a) {
        float best = 1e30f;
        for (Eigen::Index b = 0; b < chosenKeys.rows(); ++b)
            if (a != b) best = std::min(best, (chosenKeys.row(a) - chosenKeys.row(b)).norm());
        if (best < 1e30f) nearest.push_back(best);
    }
    float scale = 1e-3f;
    if (!nearest.empty()) {
        std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
        scale = std::max(scale, nearest[nearest.size() / 2]);
    }
    return MouthInterior(std::move(exemplars), std::move(chosenKeys), scale);
}

}  // namespace mp::aam

#include "synth/avatar.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "io/checked.hpp"
#include "io/container.hpp"
#include "stats/softmax_regression.hpp"

namespace mp::synth {

// ARKit's names; Left and Right are the face's own (dlib's point 54 is the
// mouth corner on the face's left, the image's right).
const std::array<const char*, kBlendshapeCount> kBlendshapeNames = {
    "jawOpen",          "mouthClose",        "mouthFunnel",        "mouthPucker",         "mouthSmileLeft",
    "mouthSmileRight",  "mouthFrownLeft",    "mouthFrownRight",    "mouthStretchLeft",    "mouthStretchRight",
    "mouthLowerDownLeft", "mouthLowerDownRight", "mouthUpperUpLeft", "mouthUpperUpRight", "mouthPressLeft",
    "mouthPressRight",  "mouthRollLower",    "mouthRollUpper"};

const std::array<const char*, kVisemeCount> kVisemeNames = {"sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS",
                                                            "nn",  "RR", "aa", "E",  "ih", "oh", "ou"};

namespace {

enum Measure {
    kJaw, kLipGap, kWidth, kCornerUpLeft, kCornerUpRight, kCornerOutLeft, kCornerOutRight, kUpperLipLeft,
    kUpperLipRight, kLowerLipLeft, kLowerLipRight, kUpperThickness, kLowerThickness, kPressLeft, kPressRight
};
static_assert(kPressRight + 1 == kMeasureCount);

struct Point {
    float x, y;
};

}  // namespace

Measures mouthMeasures(const float* lm) {
    auto p = [lm](int i) { return Point{lm[2 * i], lm[2 * i + 1]}; };
    auto dist = [&](int a, int b) { return std::hypot(p(a).x - p(b).x, p(a).y - p(b).y); };
    auto eyeCentre = [&](int first) {
        Point c{0, 0};
        for (int i = first; i < first + 6; ++i) c.x += p(i).x / 6, c.y += p(i).y / 6;
        return c;
    };
    const Point r = eyeCentre(36), l = eyeCentre(42);
    const float ocular = std::hypot(l.x - r.x, l.y - r.y);
    if (!(ocular > 0)) throw std::invalid_argument("avatar channels: the eye centres coincide");
    const float midY = 0.5f * (p(51).y + p(57).y), midX = 0.5f * (p(51).x + p(57).x);
    Measures m;
    m[kJaw] = dist(33, 8);
    m[kLipGap] = ((p(67).y - p(61).y) + (p(66).y - p(62).y) + (p(65).y - p(63).y)) / 3;
    m[kWidth] = dist(48, 54);
    m[kCornerUpLeft] = midY - p(54).y;
    m[kCornerUpRight] = midY - p(48).y;
    m[kCornerOutLeft] = std::abs(p(54).x - midX);
    m[kCornerOutRight] = std::abs(p(48).x - midX);
    m[kUpperLipLeft] = dist(33, 52);
    m[kUpperLipRight] = dist(33, 50);
    m[kLowerLipLeft] = dist(33, 56);
    m[kLowerLipRight] = dist(33, 58);
    m[kUpperThickness] = dist(51, 62);
    m[kLowerThickness] = dist(57, 66);
    m[kPressLeft] = dist(52, 63) + dist(56, 65);
    m[kPressRight] = dist(50, 61) + dist(58, 67);
    for (float& v : m) v /= ocular;
    return m;
}

namespace {

float quantile(std::vector<float> v, double q) {
    const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + long(k), v.end());
    return v[k];
}

float clamp01(float v) { return std::clamp(v, 0.0f, 1.0f); }

// The viseme regression's inputs of one frame's measures.
void visemeInputs(const AvatarCalibration& cal, const Measures& m, float* out) {
    // Beyond 3 of the speaker's ranges from rest a measure is a tracking
    // failure, not a mouth shape: clamped, it cannot dominate the fit.
    for (int k = 0; k < kMeasureCount; ++k) {
        const float z = std::clamp((m[size_t(k)] - cal.rest[k]) / std::max(cal.high[k] - cal.low[k], 1e-6f), -3.0f, 3.0f);
        out[k] = z;
        out[kMeasureCount + k] = z * z;
    }
}

}  // namespace

AvatarCalibration AvatarCalibration::fromTracked(const std::vector<Eigen::MatrixXf>& landmarks,
                                                 const std::vector<std::vector<int>>& visemes) {
    if (visemes.size() != landmarks.size()) throw std::invalid_argument("avatar calibration: one viseme track per clip");
    std::vector<Measures> frames;
    std::vector<int> labels;
    for (size_t i = 0; i < landmarks.size(); ++i) {
        const Eigen::MatrixXf& clip = landmarks[i];
        if (clip.cols() != 136) throw std::invalid_argument("avatar calibration: expected 68 landmarks per frame");
        if (Eigen::Index(visemes[i].size()) != clip.rows())
            throw std::invalid_argument("avatar calibration: clip " + std::to_string(i) + " has " +
                                        std::to_string(visemes[i].size()) + " viseme labels for " +
                                        std::to_string(clip.rows()) + " frames");
        Eigen::Matrix<float, 1, 136> row;
        for (Eigen::Index t = 0; t < clip.rows(); ++t) {
            if (!clip.row(t).allFinite()) continue;
            row = clip.row(t);
            frames.push_back(mouthMeasures(row.data()));
            labels.push_back(visemes[i][size_t(t)]);
        }
    }
    if (frames.size() < 50)
        throw std::invalid_argument("avatar calibration: " + std::to_string(frames.size()) +
                                    " tracked frames, at least 50 are needed");
    std::vector<float> gap;
    for (const auto& f : frames) gap.push_back(f[kLipGap]);
    const float closed = quantile(gap, 0.10);  // frames at rest: the lips closed
    AvatarCalibration c;
    c.rest.resize(kMeasureCount);
    c.low.resize(kMeasureCount);
    c.high.resize(kMeasureCount);
    for (int k = 0; k < kMeasureCount; ++k) {
        std::vector<float> all, rest;
        for (const auto& f : frames) {
            all.push_back(f[size_t(k)]);
            if (f[kLipGap] <= closed) rest.push_back(f[size_t(k)]);
        }
        c.rest[k] = quantile(rest, 0.5);
        c.low[k] = quantile(all, 0.01);
        c.high[k] = quantile(all, 0.99);
    }
    Eigen::Matrix<float, Eigen::Dynamic, kVisemeInputs, Eigen::RowMajor> inputs(Eigen::Index(frames.size()), kVisemeInputs);
    for (size_t t = 0; t < frames.size(); ++t) visemeInputs(c, frames[t], inputs.row(Eigen::Index(t)).data());
    c.visemeWeights = stats::fitSoftmax(inputs, labels, kVisemeCount);
    return c;
}

void AvatarCalibration::save(io::Container& c, const std::string& prefix) const {
    c.putVector(prefix + "rest", rest);
    c.putVector(prefix + "low", low);
    c.putVector(prefix + "high", high);
    c.putMatrix(prefix + "viseme_weights", visemeWeights);
}

AvatarCalibration AvatarCalibration::load(const io::Container& c, const std::string& prefix) {
    const io::Fields f(c, prefix);
    const auto n = io::Extent::exactly(kMeasureCount, "one per mouth measure");
    AvatarCalibration a{f.vector("rest", n), f.vector("low", n), f.vector("high", n),
                        f.matrix("viseme_weights", io::Extent::exactly(kVisemeCount, "one per viseme"),
                                 io::Extent::exactly(kVisemeInputs + 1, "the viseme inputs and a bias"))};
    if ((a.low.array() > a.high.array()).any()) f.fail("low", "exceeds avatar/high");
    return a;
}

AvatarFrame avatarFrame(const AvatarCalibration& cal, const float* landmarks) {
    const Measures m = mouthMeasures(landmarks);
    // Excursion from rest towards the speaker's extreme, in [0, 1].
    auto up = [&](int k) {
        const float span = cal.high[k] - cal.rest[k];
        return span > 1e-6f ? clamp01((m[size_t(k)] - cal.rest[k]) / span) : 0.0f;
    };
    auto down = [&](int k) {
        const float span = cal.rest[k] - cal.low[k];
        return span > 1e-6f ? clamp01((cal.rest[k] - m[size_t(k)]) / span) : 0.0f;
    };
    AvatarFrame a;
    a.mouthOpen = up(kLipGap);
    const float open = a.mouthOpen, jaw = up(kJaw), narrow = down(kWidth);
    auto& b = a.blendshapes;
    b = {jaw,
         clamp01(jaw - open),
         std::min(narrow, open),
         std::min(narrow, 1 - open),
         up(kCornerUpLeft),
         up(kCornerUpRight),
         down(kCornerUpLeft),
         down(kCornerUpRight),
         up(kCornerOutLeft),
         up(kCornerOutRight),
         up(kLowerLipLeft),
         up(kLowerLipRight),
         down(kUpperLipLeft),
         down(kUpperLipRight),
         std::min(down(kPressLeft), 1 - open),
         std::min(down(kPressRight), 1 - open),
         down(kLowerThickness),
         down(kUpperThickness)};

    // Visemes: the regression's probabilities.
    float x[kVisemeInputs];
    visemeInputs(cal, m, x);
    const auto& W = cal.visemeWeights;
    float top = -INFINITY;
    for (int v = 0; v < kVisemeCount; ++v) {
        float score = W(v, kVisemeInputs);
        for (int k = 0; k < kVisemeInputs; ++k) score += W(v, k) * x[k];
        a.visemes[size_t(v)] = score;
        top = std::max(top, score);
    }
    float total = 0;
    for (float& w : a.visemes) total += w = std::exp(w - top);
    for (float& w : a.visemes) w /= total;
    return a;
}

}  // namespace mp::synth

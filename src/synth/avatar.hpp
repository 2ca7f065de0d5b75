#pragma once
// Avatar channels from a face's 68 landmarks (dlib's layout, the AAM's
// shape): what a 3D avatar needs from the 2D mouth, every frame, in [0, 1]:
//  - mouthOpen: the inner lips' gap;
//  - the ARKit blend shapes the 2D mouth determines (kBlendshapeNames);
//  - the 15 Oculus visemes as weights summing to 1 (kVisemeNames).
// Each blend shape comes from one geometric measure of the landmarks, in
// inter-ocular distances so that it does not depend on the face's size
// (jaw: nose tip to chin; corners: their height above the lips' middle and
// their distance from the face's midline; lips: their thickness, and their
// centres' distance from the nose), mapped through the training speaker's
// tracked range: 0 at the speaker's rest (the median over frames with the
// lips closed), 1 at their 99th (or, for measures that shrink, 1st)
// percentile in speech; stored in the model (avatar/). The visemes are a
// multinomial logistic regression on the measures (each relative to the
// speaker's rest and range, and its square), learned from the speaker's
// tracked faces labelled by viseme (train/viseme_labels.hpp: word alignments
// and a pronouncing dictionary): lip shape only, so visemes that differ
// inside the mouth (DD, kk, nn, TH, SS) are told apart only as far as their
// lips differ.
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mp::io {
class Container;
}

namespace mp::synth {

constexpr int kBlendshapeCount = 18;
extern const std::array<const char*, kBlendshapeCount> kBlendshapeNames;
constexpr int kVisemeCount = 15;
extern const std::array<const char*, kVisemeCount> kVisemeNames;

// The geometric measures, one per frame.
constexpr int kMeasureCount = 15;
using Measures = std::array<float, kMeasureCount>;
// Throws std::invalid_argument if the eye corners coincide (not a face).
Measures mouthMeasures(const float* landmarks);  // 136 floats: x0, y0, x1, ...

// The viseme regression's inputs per frame.
constexpr int kVisemeInputs = 2 * kMeasureCount;

struct AvatarCalibration {
    Eigen::VectorXf rest, low, high;  // per measure: rest, 1st and 99th percentile
    Eigen::MatrixXf visemeWeights;    // kVisemeCount x (kVisemeInputs + 1), the last column the biases

    // From tracked faces (frames x 136; rows with NaN skipped) and a viseme
    // label per frame (-1: none). Throws std::invalid_argument with fewer than
    // 50 usable frames (2 s), or labels that do not match the frames.
    static AvatarCalibration fromTracked(const std::vector<Eigen::MatrixXf>& landmarks,
                                         const std::vector<std::vector<int>>& visemes);
    void save(io::Container& c, const std::string& prefix) const;
    static AvatarCalibration load(const io::Container& c, const std::string& prefix);  // io::FormatError if bad
};

struct AvatarFrame {
    float mouthOpen = 0;
    std::array<float, kBlendshapeCount> blendshapes{};
    std::array<float, kVisemeCount> visemes{};
};

// Does not allocate.
AvatarFrame avatarFrame(const AvatarCalibration& calibration, const float* landmarks);

}  // namespace mp::synth

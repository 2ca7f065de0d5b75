#pragma once
// The inside of the mouth (teeth, tongue, darkness) drawn from real frames.
// A whole-face PCA keeps the teeth last (they are a small share of the face's
// variance), so an AAM that fits the page draws them as a grey band. Here the
// region inside the inner lips is instead a blend of a few exemplars: real
// frames' interiors, each warped into one canonical open mouth (a raster of
// its own, at about the video's resolution), chosen by how the inner lips are
// shaped. A frame's key is its 8 inner-lip points in the mouth's own frame
// (origin between the corners, x along them, unit: the mouth's width), so it
// does not change with the head's pose or the face's size, and an exemplar
// made from one person's frames is picked for another's mouth.
//
// Drawing: the kBlend exemplars whose keys are nearest the frame's, weighted
// exp(-(d^2 - d_min^2) / 2 s^2) (s: keyScale) and normalised, times `gain`
// (a photo's brightness over the exemplars' speaker's), warped from the
// canonical mouth onto the frame's inner lips. A closed mouth has no area and
// draws nothing.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "aam/image.hpp"
#include "aam/shape.hpp"
#include "aam/warp.hpp"
#include "io/checked.hpp"
#include "io/container.hpp"

namespace mp::aam {

struct Photometric;

class MouthInterior {
public:
    static constexpr int kWidth = 48, kHeight = 32;  // the canonical mouth's raster
    static constexpr int kInnerFirst = 60, kInnerPoints = 8;  // dlib's inner lips, 60..67
    static constexpr int kKeySize = 2 * kInnerPoints;
    static constexpr int kBlend = 3;
    static constexpr int kMaxExemplars = 256;

    // One frame's interior in the canonical raster (normalised RGB over
    // warp().pixels(), 0..255) and its key.
    struct Sample {
        Eigen::VectorXf texture;
        Eigen::VectorXf key;
    };

    MouthInterior() = default;
    // Throws std::invalid_argument for mismatched sizes or a non-positive keyScale or gain.
    MouthInterior(std::vector<uint8_t> exemplars, Eigen::MatrixXf keys, float keyScale, float gain = 1);

    int count() const { return int(keys_.rows()); }
    const PiecewiseAffineWarp& warp() const { return warp_; }
    const std::vector<uint8_t>& exemplars() const { return exemplars_; }  // count() x warp().textureSize()
    const Eigen::MatrixXf& keys() const { return keys_; }                 // count() x kKeySize
    float keyScale() const { return keyScale_; }
    float gain() const { return gain_; }
    MouthInterior withGain(float gain) const;

    // The canonical open mouth (8 points in raster pixels) and its triangles
    // (indices into the 8 inner-lip points).
    static const PiecewiseAffineWarp& canonicalWarp();
    // The 8 inner-lip points of 68 landmarks.
    static Shape innerLips(const Shape& landmarks);
    // The key of 68 landmarks (zero for a mouth without width).
    static Eigen::VectorXf key(const Shape& landmarks);
    // A frame's interior, with its lighting removed (see aam/model.hpp).
    static Sample sample(const Image& frame, const Shape& landmarks, const Photometric& light);

    // The exemplars drawn for a frame with these landmarks: kBlend indices
    // (-1 past count()) and weights summing to 1.
    void choose(const Shape& landmarks, std::array<int, kBlend>& index, std::array<float, kBlend>& weight) const;
    // Their blend (times gain), textureSize() floats.
    void texture(const Shape& landmarks, float* out) const;
    // Draws the interior onto the frame's inner lips, with `light` applied.
    void renderOver(const Shape& landmarks, const Photometric& light, Image& target) const;

    void save(io::Container& c, const std::string& prefix) const;
    // Throws io::FormatError naming the field.
    static MouthInterior load(const io::Fields& f);

private:
    PiecewiseAffineWarp warp_ = canonicalWarp();
    std::vector<uint8_t> exemplars_;
    Eigen::MatrixXf keys_;
    float keyScale_ = 1, gain_ = 1;
};

// `count` exemplars (at most the samples') from frames' samples: k-means on
// the keys, each cluster represented by its member nearest the centre (a real
// frame, so as sharp as the video, not an average). keyScale: the median
// distance from an exemplar to its nearest other. Throws std::invalid_argument
// for fewer than 2 samples or count < 2.
MouthInterior buildMouthInterior(const std::vector<MouthInterior::Sample>& samples, int count, uint64_t seed = 1);

}  // namespace mp::aam

#pragma once
// The trained Active Appearance Model: a face described by one vector of combined
// appearance parameters c, from which shape (68 landmarks in video pixels at the
// reference pose) and texture (RGB in the mean-shape frame) are linear:
//     shape   = meanShape   + shapeBasis   * c
//     texture = meanTexture + textureBasis * c
// A frame's full description adds the head pose (a similarity relative to the
// reference pose) and a per-channel gain/offset of the lighting.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "aam/image.hpp"
#include "aam/mouth_interior.hpp"
#include "aam/shape.hpp"
#include "aam/warp.hpp"
#include "io/container.hpp"

namespace mp::aam {

// Lighting of a frame relative to the model: raw = gain * normalised + offset, per channel.
struct Photometric {
    std::array<float, 3> gain{1, 1, 1}, offset{0, 0, 0};
};

// Estimates the lighting that maps `reference` to `texture` (least squares per channel)
// and removes it from `texture` in place. Both are interleaved RGB of the same size.
Photometric normalisePhotometric(float* texture, const float* reference, int pixels);
void applyPhotometric(const Photometric& p, float* texture, int pixels);

struct FrameParams {
    Eigen::VectorXf params;  // combined appearance parameters
    Similarity pose;         // video pixels <- reference pose (identity: at the reference pose)
    Photometric light;
};

// How the model was built; kept with it for reports.
struct AamStats {
    int shapeModes = 0, textureModes = 0;
    double shapeVariance = 0, textureVariance = 0, combinedVariance = 0;  // fractions kept
    int trainingShapes = 0, trainingTextures = 0;
};

class AamModel {
public:
    static constexpr const char* kKind = "aam";
    static constexpr uint32_t kVersion = 1;
    // Bounds on a loaded AAM (a file outside them is refused).
    static constexpr int kMaxFrameSide = 8192;
    static constexpr int kMaxPoints = 4096;
    static constexpr int kMaxParams = 1024;
    static constexpr int kMaxTriangles = 8192;
    static constexpr int kMaxTextureSide = 4096;
    static constexpr int64_t kMaxTexturePixels = int64_t(1) << 22;  // texture raster, width x height

    struct Parts {
        int frameWidth = 0, frameHeight = 0;
        Similarity referencePose;  // video pixels <- unit-norm Procrustes mean
        Shape meanShape;           // video pixels at the reference pose
        Eigen::MatrixXf shapeBasis;    // 136 x P
        std::vector<Triangle> triangles;
        PiecewiseAffineWarp warp;       // texture frame
        Eigen::VectorXf meanTexture;    // textureSize
        Eigen::MatrixXf textureBasis;   // textureSize x P
        Eigen::VectorXf paramVariance;  // P, variance of each parameter over the training frames
        float shapeWeight = 1;          // W_s: texture units per pixel of shape
        Image background;
        AamStats stats;
        int basisBits = 8;              // quantisation of textureBasis when saved (8 or 16)
        // The inside of the mouth drawn over the texture from real frames
        // (aam/mouth_interior.hpp); none: the texture's own.
        std::optional<MouthInterior> interior;
    };

    AamModel() = default;
    explicit AamModel(Parts parts);

    int paramCount() const { return int(p_.shapeBasis.cols()); }
    int frameWidth() const { return p_.frameWidth; }
    int frameHeight() const { return p_.frameHeight; }
    int pointCount() const { return int(p_.meanShape.size() / 2); }
    const Parts& parts() const { return p_; }
    const PiecewiseAffineWarp& warp() const { return p_.warp; }
    const Shape& meanShape() const { return p_.meanShape; }
    const Eigen::VectorXf& paramVariance() const { return p_.paramVariance; }
    const Image& background() const { return p_.background; }
    const AamStats& stats() const { return p_.stats; }
    const std::optional<MouthInterior>& interior() const { return p_.interior; }
    void setInterior(std::optional<MouthInterior> interior) { p_.interior = std::move(interior); }

    // Landmarks (x0, y0, ...) in video pixels at the reference pose. The pointer
    // overload writes 2 * pointCount() floats and allocates nothing.
    Eigen::VectorXf shapeFromParams(const Eigen::VectorXf& c) const;
    void shapeFromParams(const float* c, float* shapeOut) const;
    // Photometrically normalised texture, RGB interleaved over warp().pixels(), 0..255.
    Eigen::VectorXf textureFromParams(const Eigen::VectorXf& c) const;
    void textureFromParams(const float* c, float* textureOut) const;

    // Landmarks of a frame with its pose and parameters.
    Shape framedShape(const FrameParams& f) const;

    // Parameters of a frame given its landmarks: pose by alignment to the mean shape,
    // texture sampled under the landmarks and normalised, both projected on the model.
    // Throws std::invalid_argument for a frame of the wrong size or wrong point count.
    FrameParams project(const Shape& landmarks, const Image& frame) const;
    // Parameters from a normalised shape (reference pose) and texture.
    Eigen::VectorXf paramsFrom(const Shape& referenceShape, const Eigen::VectorXf& normalisedTexture) const;

    // CPU reference renderer: the face of `f` drawn over `target` (a video frame),
    // the mouth's interior (if the model has one) over it.
    // `coverage`, if given, marks the pixels drawn; `feather` fades the mesh border in.
    void renderOver(const FrameParams& f, Image& target, std::vector<uint8_t>* coverage = nullptr,
                    bool feather = false) const;
    // The face at the reference pose and neutral lighting over the background (feathered).
    Image render(const Eigen::VectorXf& c) const;

    // Arrays and metadata under `prefix` (e.g. "aam/"), so a full model file can hold them.
    void save(io::Container& c, const std::string& prefix = "aam/") const;
    static AamModel load(const io::Container& c, const std::string& prefix = "aam/");
    void save(const std::string& path) const;  // a container of kind "aam"
    // An AAM file, or any container holding one under "aam/".
    static AamModel load(const std::string& path);

private:
    void requireParams(Eigen::Index n, const char* what) const;
    Parts p_;
};

}  // namespace mp::aam

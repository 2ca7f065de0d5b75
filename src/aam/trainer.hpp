#pragma once
// Building an AAM from landmarked frames, in two stages so that frames need not
// all be held at once: the shape model needs only the landmarks of every
// training frame; the texture and combined models need the pixels of a subset.
#include <vector>

#include "aam/model.hpp"
#include "aam/pca.hpp"

namespace mp::aam {

struct TrainingOptions {
    double shapeVariance = 0.95, textureVariance = 0.95, combinedVariance = 0.95;  // fractions kept
    int textureWidth = 64;  // width of the face in the texture frame, pixels (see README: size vs PSNR)
    int basisBits = 8;      // quantisation of the saved texture basis
};

class AamTrainer {
public:
    // Stage 1: Procrustes alignment, reference pose, shape PCA, mesh and texture
    // frame from the landmarks (video pixels) of all training frames.
    // Throws std::invalid_argument for bad options or too few shapes.
    AamTrainer(const std::vector<Shape>& shapes, int frameWidth, int frameHeight, TrainingOptions options);

    const PiecewiseAffineWarp& warp() const { return warp_; }
    const Pca& shapePca() const { return shapePca_; }
    const Shape& meanShape() const { return shapePca_.mean; }  // video pixels at the reference pose
    const Similarity& referencePose() const { return referencePose_; }
    int procrustesIterations() const { return procrustesIterations_; }

    // Stage 2: the model from raw textures (rows, from warp().sample) of a subset of
    // frames with those frames' landmarks, and a background image of the frame size.
    AamModel build(const Eigen::MatrixXf& textures, const std::vector<Shape>& landmarks, Image background) const;

private:
    int frameWidth_, frameHeight_;
    TrainingOptions options_;
    Similarity referencePose_;
    Pca shapePca_;
    std::vector<Triangle> triangles_;
    PiecewiseAffineWarp warp_;
    int trainingShapes_ = 0, procrustesIterations_ = 0;
};

// Per-pixel median (by brightness) of same-sized images: a background without the moving parts.
Image medianImage(const std::vector<Image>& images);

// The input image nearest (sum of absolute RGB differences) to their per-pixel
// median: one real, coherent frame. The per-pixel median itself, where hair and
// forehead meet, stitches together pixels of different frames and MPEG colour
// fringes (an orange patch on GRID s1's forehead); the frame nearest to it has
// the median's typical pose and lighting without the patchwork.
Image medoidImage(const std::vector<Image>& images);

}  // namespace mp::aam

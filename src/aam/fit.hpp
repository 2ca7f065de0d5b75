#pragma once
// AAM search (Cootes, Edwards and Taylor's fixed-Jacobian method): parameters are
// updated by dp = -R r, where r is the texture residual (the image sampled under the
// current shape, photometrically normalised, minus the model's texture) and
// R = (J^T J)^-1 J^T for the residual's Jacobian J. J is estimated once by finite
// differences on images synthesised from the model itself, so fitting needs no
// training frames. A step is taken only if it lowers |r|^2 (halved up to 3 times).
#include <Eigen/Core>

#include "aam/model.hpp"

namespace mp::aam {

struct FitOptions {
    int maxIterations = 20;
    float maxSigma = 3;  // parameters are kept within this many standard deviations
};

struct FitResult {
    FrameParams frame;
    double startError = 0, finalError = 0;  // mean squared texture residual (per value, 0..255 units)
    int iterations = 0;                     // accepted steps
};

class AamFitter {
public:
    // Keeps a reference to `model`, which must outlive the fitter.
    explicit AamFitter(const AamModel& model, FitOptions options = {});

    // Search from a starting shape (e.g. dlib's landmarks): its projection is the start.
    FitResult fit(const Image& frame, const Shape& startLandmarks) const;
    FitResult fit(const Image& frame, const FrameParams& start) const;

    // Mean squared texture residual of `f` on `frame`; sets f.light to the lighting it estimates.
    double residual(const Image& frame, FrameParams& f, Eigen::VectorXf* r = nullptr) const;

    int updateParameters() const { return int(update_.rows()); }  // appearance params + 4 pose

private:
    // f with the increment dp (appearance params, then pose about the face centre) applied.
    FrameParams step(const FrameParams& f, const Eigen::VectorXf& dp) const;
    void estimateUpdate();

    const AamModel& model_;
    FitOptions options_;
    Eigen::Vector2f centre_;    // of the mean shape: pose increments turn and scale about it
    Eigen::MatrixXf update_;    // R: (P + 4) x textureSize
};

}  // namespace mp::aam

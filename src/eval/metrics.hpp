#pragma once
// Error measures for speech animation: RMS error of appearance-model
// parameters (Deena & Galata's measure), smoothness (error of first
// differences), Pearson correlation, and mouth-landmark measures on
// 68-point (dlib / iBUG 300-W) landmark arrays.
//
// All frame matrices are [T, D]: one row per video frame. Landmark rows hold
// 136 values, point i at columns 2i (x) and 2i+1 (y), in pixels.
#include <Eigen/Core>
#include <vector>

namespace mp::eval {

// sqrt( (1 / (T*D)) * sum_t sum_d (predicted_td - truth_td)^2 ): the root of
// the mean squared error over every frame and every dimension. This is what
// "RMS error between AAM feature vectors" means throughout the project.
// Throws std::invalid_argument when the shapes differ or are empty.
double rmsError(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth);

// The same, pooled over several sequences (every frame weighs the same, so
// long sequences count more): sqrt(sum of squared errors / total entries).
double rmsError(const std::vector<Eigen::MatrixXd>& predicted,
                const std::vector<Eigen::MatrixXd>& truth);

// Row-wise first differences x_t - x_{t-1}: [T-1, D] (empty when T < 2).
Eigen::MatrixXd firstDifferences(const Eigen::MatrixXd& x);

// rmsError of the first differences: how far the predicted motion (not the
// pose) is from the true motion; a jittery or over-smoothed prediction scores
// badly. Needs T >= 2.
double rmsDeltaError(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth);

// Pearson correlation of two equally long signals. NaN when either signal is
// constant (the correlation is undefined, e.g. for a mean-face prediction).
// Throws on different lengths or fewer than 2 samples.
double pearson(const Eigen::VectorXd& x, const Eigen::VectorXd& y);

// Point ranges of the 68-point scheme used below.
namespace landmarks68 {
constexpr int kPoints = 68;
constexpr int kRightEyeFirst = 36, kLeftEyeFirst = 42, kEyePoints = 6;
constexpr int kMouthFirst = 48, kMouthPoints = 20;  // points 48-67
}  // namespace landmarks68

// LMD: mean Euclidean distance (pixels) between predicted and true positions
// of the 20 mouth points (48-67), over all frames and points.
double mouthLandmarkDistance(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth);

// Per-frame mouth opening: the mean vertical gap between the upper inner lip
// (points 61, 62, 63) and the lower inner lip (67, 66, 65), lower y minus
// upper y (image y grows downwards, so an open mouth is positive), divided by
// the inter-ocular distance (between the centres of points 36-41 and 42-47)
// so that it does not depend on face size. Returns [T].
Eigen::VectorXd mouthOpening(const Eigen::MatrixXd& landmarks);

}  // namespace mp::eval

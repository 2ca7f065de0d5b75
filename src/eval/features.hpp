#pragma once
// Feature helpers shared by the methods: context windows of audio frames,
// per-dimension standardisation, and position + velocity stacking.
#include <Eigen/Core>
#include <vector>

namespace mp::eval {

// Row t = [y_{t-past}, ..., y_t, ..., y_{t+future}] of one sequence (frames
// beyond its ends repeat the first/last frame), oldest first.
Eigen::MatrixXd contextWindows(const Eigen::MatrixXd& frames, int past, int future);

// Per-dimension z-scoring with statistics of the training data. Constant
// dimensions keep scale 1 (they map to 0).
class Standardiser {
public:
    Standardiser() = default;
    explicit Standardiser(const std::vector<Eigen::MatrixXd>& training);
    Eigen::MatrixXd apply(const Eigen::MatrixXd& x) const;
    const Eigen::RowVectorXd& mean() const { return mean_; }
    const Eigen::RowVectorXd& scale() const { return scale_; }

private:
    Eigen::RowVectorXd mean_, scale_;
};

// [z_t, z_t - z_{t-1}] for t = 1..T-1: [T-1, 2V] (frame 0 has no velocity).
Eigen::MatrixXd positionsAndVelocities(const Eigen::MatrixXd& visual);

}  // namespace mp::eval

#include "eval/features.hpp"

#include <algorithm>
#include <stdexcept>

#include "stats/hmm.hpp"

namespace mp::eval {

Eigen::MatrixXd contextWindows(const Eigen::MatrixXd& frames, int past, int future) {
    if (past < 0 || future < 0) throw std::invalid_argument("contextWindows: past and future must be >= 0");
    const Eigen::Index T = frames.rows(), D = frames.cols();
    const int width = past + 1 + future;
    Eigen::MatrixXd out(T, D * width);
    for (Eigen::Index t = 0; t < T; ++t)
        for (int k = 0; k < width; ++k) {
            const Eigen::Index s = std::min<Eigen::Index>(std::max<Eigen::Index>(t - past + k, 0), T - 1);
            out.block(t, k * D, 1, D) = frames.row(s);
        }
    return out;
}

Standardiser::Standardiser(const std::vector<Eigen::MatrixXd>& training) {
    const Eigen::MatrixXd all = stats::stackRows(training);
    if (all.rows() == 0) throw std::invalid_argument("Standardiser: no training frames");
    mean_ = all.colwise().mean();
    scale_ = ((all.rowwise() - mean_).colwise().squaredNorm() / double(all.rows())).cwiseSqrt();
    for (Eigen::Index j = 0; j < scale_.size(); ++j)
        if (!(scale_[j] > 0)) scale_[j] = 1;
}

Eigen::MatrixXd Standardiser::apply(const Eigen::MatrixXd& x) const {
    if (x.cols() != mean_.size()) throw std::invalid_argument("Standardiser: wrong feature width");
    return (x.rowwise() - mean_).array().rowwise() / scale_.array();
}

Eigen::MatrixXd positionsAndVelocities(const Eigen::MatrixXd& visual) {
    const Eigen::Index n = visual.rows(), v = visual.cols();
    if (n < 2) return Eigen::MatrixXd(0, 2 * v);
    Eigen::MatrixXd out(n - 1, 2 * v);
    out.leftCols(v) = visual.bottomRows(n - 1);
    out.rightCols(v) = visual.bottomRows(n - 1) - visual.topRows(n - 1);
    return out;
}

}  // namespace mp::eval

#include "eval/metrics.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace mp::eval {
namespace {

void requireSameShape(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const char* what) {
    if (a.rows() != b.rows() || a.cols() != b.cols())
        throw std::invalid_argument(std::string(what) + ": shapes differ (" +
                                    std::to_string(a.rows()) + "x" + std::to_string(a.cols()) +
                                    " vs " + std::to_string(b.rows()) + "x" +
                                    std::to_string(b.cols()) + ")");
    if (a.size() == 0) throw std::invalid_argument(std::string(what) + ": empty input");
}

void requireLandmarks(const Eigen::MatrixXd& l, const char* what) {
    if (l.cols() != 2 * landmarks68::kPoints)
        throw std::invalid_argument(std::string(what) + ": landmark rows must hold 136 values, got " +
                                    std::to_string(l.cols()));
}

Eigen::Vector2d point(const Eigen::MatrixXd& l, Eigen::Index t, int i) {
    return {l(t, 2 * i), l(t, 2 * i + 1)};
}

Eigen::Vector2d centre(const Eigen::MatrixXd& l, Eigen::Index t, int first, int count) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int i = first; i < first + count; ++i) c += point(l, t, i);
    return c / count;
}

}  // namespace

double rmsError(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth) {
    requireSameShape(predicted, truth, "rmsError");
    return std::sqrt((predicted - truth).squaredNorm() / double(predicted.size()));
}

double rmsError(const std::vector<Eigen::MatrixXd>& predicted,
                const std::vector<Eigen::MatrixXd>& truth) {
    if (predicted.size() != truth.size() || predicted.empty())
        throw std::invalid_argument("rmsError: need the same, non-zero number of sequences");
    double sum = 0, count = 0;
    for (size_t i = 0; i < predicted.size(); ++i) {
        requireSameShape(predicted[i], truth[i], "rmsError");
        sum += (predicted[i] - truth[i]).squaredNorm();
        count += double(predicted[i].size());
    }
    return std::sqrt(sum / count);
}

Eigen::MatrixXd firstDifferences(const Eigen::MatrixXd& x) {
    if (x.rows() < 2) return Eigen::MatrixXd(0, x.cols());
    return x.bottomRows(x.rows() - 1) - x.topRows(x.rows() - 1);
}

double rmsDeltaError(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth) {
    requireSameShape(predicted, truth, "rmsDeltaError");
    if (predicted.rows() < 2) throw std::invalid_argument("rmsDeltaError: needs at least 2 frames");
    return rmsError(firstDifferences(predicted), firstDifferences(truth));
}

double pearson(const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
    if (x.size() != y.size()) throw std::invalid_argument("pearson: signals differ in length");
    if (x.size() < 2) throw std::invalid_argument("pearson: needs at least 2 samples");
    // Compared exactly: the rounding of a constant signal's mean would
    // otherwise leave tiny deviations that correlate at random.
    if (x.minCoeff() == x.maxCoeff() || y.minCoeff() == y.maxCoeff())
        return std::numeric_limits<double>::quiet_NaN();
    const Eigen::VectorXd dx = x.array() - x.mean();
    const Eigen::VectorXd dy = y.array() - y.mean();
    return dx.dot(dy) / std::sqrt(dx.squaredNorm() * dy.squaredNorm());
}

double mouthLandmarkDistance(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth) {
    requireSameShape(predicted, truth, "mouthLandmarkDistance");
    requireLandmarks(predicted, "mouthLandmarkDistance");
    double sum = 0;
    for (Eigen::Index t = 0; t < predicted.rows(); ++t)
        for (int i = landmarks68::kMouthFirst; i < landmarks68::kMouthFirst + landmarks68::kMouthPoints; ++i)
            sum += (point(predicted, t, i) - point(truth, t, i)).norm();
    return sum / double(predicted.rows() * landmarks68::kMouthPoints);
}

Eigen::VectorXd mouthOpening(const Eigen::MatrixXd& landmarks) {
    requireLandmarks(landmarks, "mouthOpening");
    using namespace landmarks68;
    static constexpr int kUpper[3] = {61, 62, 63}, kLower[3] = {67, 66, 65};
    Eigen::VectorXd opening(landmarks.rows());
    for (Eigen::Index t = 0; t < landmarks.rows(); ++t) {
        double gap = 0;
        for (int k = 0; k < 3; ++k) gap += landmarks(t, 2 * kLower[k] + 1) - landmarks(t, 2 * kUpper[k] + 1);
        const double ocular = (centre(landmarks, t, kLeftEyeFirst, kEyePoints) -
                               centre(landmarks, t, kRightEyeFirst, kEyePoints)).norm();
        if (!(ocular > 0))
            throw std::invalid_argument("mouthOpening: eye centres coincide in frame " + std::to_string(t));
        opening[t] = gap / 3.0 / ocular;
    }
    return opening;
}

}  // namespace mp::eval

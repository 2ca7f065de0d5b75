#include "eval/trajectory.hpp"

#include <Eigen/Cholesky>
#include <stdexcept>
#include <string>

namespace mp::eval {
namespace {

Eigen::Index checkedDim(const TrajectoryTerms& terms) {
    if (terms.precision.empty()) throw std::invalid_argument("solveTrajectory: no frames");
    if (terms.precision.size() != terms.linear.size())
        throw std::invalid_argument("solveTrajectory: precision and linear terms differ in frame count");
    const Eigen::Index twoP = terms.precision[0].rows();
    if (twoP == 0 || twoP % 2 != 0) throw std::invalid_argument("solveTrajectory: precision must be 2P x 2P");
    for (size_t t = 0; t < terms.precision.size(); ++t)
        if (terms.precision[t].rows() != twoP || terms.precision[t].cols() != twoP ||
            terms.linear[t].size() != twoP)
            throw std::invalid_argument("solveTrajectory: frame " + std::to_string(t) + " has the wrong size");
    return twoP / 2;
}

}  // namespace

Eigen::MatrixXd solveTrajectory(const TrajectoryTerms& terms) {
    const Eigen::Index p = checkedDim(terms);
    const size_t n = terms.precision.size();
    // Normal equations H z = g: diagonal blocks D_t, sub-diagonal E_t = H_{t,t-1}.
    std::vector<Eigen::MatrixXd> diag(n, Eigen::MatrixXd::Zero(p, p)), sub(n);
    std::vector<Eigen::VectorXd> rhs(n, Eigen::VectorXd::Zero(p));
    diag[0] += terms.precision[0].topLeftCorner(p, p);
    rhs[0] += terms.linear[0].head(p);
    for (size_t t = 1; t < n; ++t) {
        const Eigen::MatrixXd& w = terms.precision[t];
        const auto wzz = w.topLeftCorner(p, p), wzd = w.topRightCorner(p, p);
        const auto wdz = w.bottomLeftCorner(p, p), wdd = w.bottomRightCorner(p, p);
        const auto hz = terms.linear[t].head(p), hd = terms.linear[t].tail(p);
        // o_t = A z_t + B z_{t-1} with A = [I; I], B = [0; -I].
        diag[t] += wzz + wzd + wdz + wdd;  // A' W A
        diag[t - 1] += wdd;                // B' W B
        sub[t] = -(wzd + wdd);             // A' W B
        rhs[t] += hz + hd;
        rhs[t - 1] -= hd;
    }
    // Block Cholesky H = L L': L has diagonal blocks L_t and sub-diagonal C_t.
    std::vector<Eigen::LLT<Eigen::MatrixXd>> chol(n);
    std::vector<Eigen::MatrixXd> c(n);
    std::vector<Eigen::VectorXd> y(n);
    for (size_t t = 0; t < n; ++t) {
        Eigen::MatrixXd schur = diag[t];
        Eigen::VectorXd r = rhs[t];
        if (t > 0) {
            // C_t = E_t L_{t-1}^-T.
            c[t] = chol[t - 1].matrixL().solve(sub[t].transpose()).transpose();
            schur -= c[t] * c[t].transpose();
            r -= c[t] * y[t - 1];
        }
        chol[t].compute(schur);
        if (chol[t].info() != Eigen::Success)
            throw std::runtime_error("solveTrajectory: system not positive definite at frame " + std::to_string(t));
        y[t] = chol[t].matrixL().solve(r);
    }
    Eigen::MatrixXd z(Eigen::Index(n), p);
    for (size_t t = n; t-- > 0;) {
        Eigen::VectorXd r = y[t];
        if (t + 1 < n) r -= c[t + 1].transpose() * z.row(Eigen::Index(t + 1)).transpose();
        z.row(Eigen::Index(t)) = chol[t].matrixU().solve(r).transpose();
    }
    return z;
}

double trajectoryObjective(const TrajectoryTerms& terms, const Eigen::MatrixXd& z) {
    const Eigen::Index p = checkedDim(terms);
    if (z.rows() != Eigen::Index(terms.precision.size()) || z.cols() != p)
        throw std::invalid_argument("trajectoryObjective: trajectory has the wrong shape");
    const Eigen::VectorXd z0 = z.row(0).transpose();
    double j = z0.dot(terms.precision[0].topLeftCorner(p, p) * z0) - 2 * terms.linear[0].head(p).dot(z0);
    for (size_t t = 1; t < terms.precision.size(); ++t) {
        Eigen::VectorXd o(2 * p);
        o << z.row(Eigen::Index(t)).transpose(), (z.row(Eigen::Index(t)) - z.row(Eigen::Index(t - 1))).transpose();
        j += o.dot(terms.precision[t] * o) - 2 * terms.linear[t].dot(o);
    }
    return j;
}

}  // namespace mp::eval

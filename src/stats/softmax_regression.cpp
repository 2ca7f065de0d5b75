#include "stats/softmax_regression.hpp"

#include <stdexcept>

#include "gp/optimize.hpp"

namespace mp::stats {

Eigen::MatrixXf fitSoftmax(const Eigen::MatrixXf& X, const std::vector<int>& labels, int classes,
                           const SoftmaxOptions& options) {
    if (Eigen::Index(labels.size()) != X.rows()) throw std::invalid_argument("fitSoftmax: one label per sample");
    std::vector<Eigen::Index> rows;
    for (size_t i = 0; i < labels.size(); ++i)
        if (labels[i] >= 0 && labels[i] < classes) rows.push_back(Eigen::Index(i));
    if (rows.empty()) throw std::invalid_argument("fitSoftmax: no labelled samples");
    const Eigen::Index n = Eigen::Index(rows.size()), d = X.cols() + 1, C = classes;
    Eigen::MatrixXd A(n, d);  // the samples with a constant 1
    Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(n, C);
    for (Eigen::Index i = 0; i < n; ++i) {
        A.row(i).head(d - 1) = X.row(rows[size_t(i)]).cast<double>();
        A(i, d - 1) = 1;
        Y(i, labels[size_t(rows[size_t(i)])]) = 1;
    }
    const double l2 = options.l2;
    const gp::Objective objective = [&](const Eigen::VectorXd& w, Eigen::VectorXd& grad) {
        const Eigen::Map<const Eigen::MatrixXd> W(w.data(), C, d);
        Eigen::MatrixXd S = A * W.transpose();  // n x C scores
        double nll = 0;
        for (Eigen::Index i = 0; i < n; ++i) {
            const double top = S.row(i).maxCoeff();
            S.row(i).array() = (S.row(i).array() - top).exp();
            const double z = S.row(i).sum();
            S.row(i) /= z;
            nll -= std::log(std::max(1e-300, (S.row(i).array() * Y.row(i).array()).sum()));
        }
        Eigen::Map<Eigen::MatrixXd> G(grad.data(), C, d);
        G = (S - Y).transpose() * A / double(n);
        G.leftCols(d - 1) += l2 * W.leftCols(d - 1);
        return nll / double(n) + 0.5 * l2 * W.leftCols(d - 1).squaredNorm();
    };
    gp::OptimizeOptions opt;
    opt.maxIterations = options.iterations;
    const gp::OptimizeResult r = gp::minimize(objective, Eigen::VectorXd::Zero(C * d), opt);
    return Eigen::Map<const Eigen::MatrixXd>(r.x.data(), C, d).cast<float>();
}

}  // namespace mp::stats

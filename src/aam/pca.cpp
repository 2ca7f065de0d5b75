#include "aam/pca.hpp"

#include <Eigen/Eigenvalues>
#include <stdexcept>
#include <string>

namespace mp::aam {

double Pca::keptFraction() const { return totalVariance > 0 ? variances.sum() / totalVariance : 1.0; }

Pca fitPca(const Eigen::MatrixXf& samples, double varianceFraction, int maxComponents, bool centred) {
    const Eigen::Index n = samples.rows(), d = samples.cols();
    if (n < 2) throw std::invalid_argument("fitPca: needs at least 2 samples, got " + std::to_string(n));
    if (!(varianceFraction > 0 && varianceFraction <= 1))
        throw std::invalid_argument("fitPca: variance fraction must be in (0, 1], got " + std::to_string(varianceFraction));
    Pca p;
    p.mean = centred ? Eigen::VectorXf(samples.colwise().mean().transpose()) : Eigen::VectorXf::Zero(d);
    const Eigen::MatrixXd x = (samples.rowwise() - p.mean.transpose()).cast<double>();

    // Eigen-decompose whichever of X^T X (D x D) and X X^T (N x N) is smaller; they
    // share their non-zero eigenvalues, and X^T u / sqrt(lambda) maps the Gram
    // matrix's eigenvectors u to the covariance's.
    const bool gram = n < d;
    const Eigen::MatrixXd m = gram ? Eigen::MatrixXd(x * x.transpose()) : Eigen::MatrixXd(x.transpose() * x);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m);
    if (eig.info() != Eigen::Success) throw std::runtime_error("fitPca: eigen-decomposition failed");
    const Eigen::VectorXd values = eig.eigenvalues().reverse().cwiseMax(0.0) / double(n - 1);
    p.totalVariance = values.sum();

    int k = 0;
    double kept = 0;
    const int cap = maxComponents > 0 ? maxComponents : int(values.size());
    while (k < cap && k < values.size() && values[k] > 0 && kept < varianceFraction * p.totalVariance - 1e-12)
        kept += values[k++];
    k = std::max(k, 1);

    p.variances = values.head(k).cast<float>();
    const Eigen::MatrixXd vectors = eig.eigenvectors().rowwise().reverse().leftCols(k);
    if (gram) {
        Eigen::MatrixXd b = x.transpose() * vectors;
        for (int j = 0; j < k; ++j) b.col(j) /= std::max(b.col(j).norm(), 1e-300);
        p.basis = b.cast<float>();
    } else {
        p.basis = vectors.cast<float>();
    }
    return p;
}

}  // namespace mp::aam

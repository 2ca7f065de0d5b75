#pragma once
// Principal component analysis keeping a chosen fraction of the variance.
#include <Eigen/Core>

namespace mp::aam {

struct Pca {
    Eigen::VectorXf mean;       // D
    Eigen::MatrixXf basis;      // D x k, orthonormal columns, by decreasing variance
    Eigen::VectorXf variances;  // k eigenvalues (variance along each column)
    double totalVariance = 0;   // trace of the covariance (all D dimensions)

    int components() const { return int(basis.cols()); }
    double keptFraction() const;  // variances.sum() / totalVariance
    Eigen::VectorXf project(const Eigen::VectorXf& x) const { return basis.transpose() * (x - mean); }
    Eigen::VectorXf reconstruct(const Eigen::VectorXf& b) const { return mean + basis * b; }
};

// PCA of the rows of `samples` (N x D) keeping the fewest components whose variance
// reaches `varianceFraction` of the total (0 < fraction <= 1), at most `maxComponents`
// (<= 0: no cap). With `centred` false the data are taken as already zero-mean.
// Works through the N x N Gram matrix when N < D, so wide texture data is cheap.
// Throws std::invalid_argument for fewer than 2 samples or a fraction outside (0, 1].
Pca fitPca(const Eigen::MatrixXf& samples, double varianceFraction, int maxComponents = 0, bool centred = true);

}  // namespace mp::aam

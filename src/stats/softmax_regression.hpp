#pragma once
// Multinomial logistic regression: P(class c | x) = softmax(W [x; 1])_c,
// fitted by maximum likelihood with an L2 penalty on the weights (not the
// biases), minimised by scaled conjugate gradients (gp/optimize.hpp).
#include <vector>

#include <Eigen/Core>

namespace mp::stats {

struct SoftmaxOptions {
    double l2 = 1e-3;     // penalty per weight, against the mean log-likelihood per sample
    int iterations = 300;
};

// X: samples x d; labels in [0, classes) (others, e.g. -1, are skipped).
// Returns W: classes x (d + 1), the last column the biases. Throws
// std::invalid_argument if no sample has a label.
Eigen::MatrixXf fitSoftmax(const Eigen::MatrixXf& X, const std::vector<int>& labels, int classes,
                           const SoftmaxOptions& options = {});

}  // namespace mp::stats

// Multinomial logistic regression (stats/softmax_regression.hpp): it
// separates three Gaussian classes about as well as the Bayes rule does,
// unlabelled samples change nothing, and nothing to learn from is an error.
#include <gtest/gtest.h>

#include <cmath>

#include "common/random.hpp"
#include "stats/softmax_regression.hpp"

using namespace mp;

namespace {

// Three classes in 2-D with equal covariance: the Bayes rule is linear.
struct Blobs {
    Eigen::MatrixXf X;
    std::vector<int> y;
};

Blobs blobs(int n, uint64_t seed) {
    const float centres[3][2] = {{0, 0}, {3, 0}, {0, 3}};
    Rng rng(seed);
    Blobs b{Eigen::MatrixXf(n, 2), std::vector<int>(size_t(n))};
    for (int i = 0; i < n; ++i) {
        const int c = i % 3;
        b.y[size_t(i)] = c;
        b.X(i, 0) = centres[c][0] + float(rng.normal());
        b.X(i, 1) = centres[c][1] + float(rng.normal());
    }
    return b;
}

int argmax(const Eigen::MatrixXf& W, const Eigen::RowVectorXf& x) {
    Eigen::VectorXf s = W.leftCols(x.size()) * x.transpose() + W.col(x.size());
    Eigen::Index k;
    s.maxCoeff(&k);
    return int(k);
}

}  // namespace

TEST(Softmax, SeparatesGaussianClassesAsWellAsTheBayesRule) {
    const Blobs train = blobs(600, 1), test = blobs(3000, 2);
    const Eigen::MatrixXf W = stats::fitSoftmax(train.X, train.y, 3);
    ASSERT_EQ(W.rows(), 3);
    ASSERT_EQ(W.cols(), 3);
    const float centres[3][2] = {{0, 0}, {3, 0}, {0, 3}};
    int right = 0, bayes = 0;
    for (int i = 0; i < test.X.rows(); ++i) {
        right += argmax(W, test.X.row(i)) == test.y[size_t(i)];
        int best = 0;
        float nearest = INFINITY;
        for (int c = 0; c < 3; ++c) {
            const float d = std::hypot(test.X(i, 0) - centres[c][0], test.X(i, 1) - centres[c][1]);
            if (d < nearest) nearest = d, best = c;
        }
        bayes += best == test.y[size_t(i)];
    }
    EXPECT_GT(bayes, 2400);                    // about 0.87 of 3000
    EXPECT_GT(right, bayes - 45) << right << " against the Bayes rule's " << bayes;  // within 1.5 %
}

TEST(Softmax, UnlabelledSamplesAreSkippedAndNoLabelsIsAnError) {
    Blobs b = blobs(300, 3);
    const Eigen::MatrixXf W = stats::fitSoftmax(b.X, b.y, 3);
    b.X.conservativeResize(400, 2);
    b.X.bottomRows(100).setConstant(50.0f);  // far away, but unlabelled
    b.y.resize(400, -1);
    const Eigen::MatrixXf same = stats::fitSoftmax(b.X, b.y, 3);
    EXPECT_LT((W - same).cwiseAbs().maxCoeff(), 1e-4f);
    EXPECT_THROW(stats::fitSoftmax(b.X, std::vector<int>(400, -1), 3), std::invalid_argument);
    EXPECT_THROW(stats::fitSoftmax(b.X, std::vector<int>(10, 0), 3), std::invalid_argument);
}

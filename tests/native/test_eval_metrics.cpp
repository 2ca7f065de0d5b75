#include <gtest/gtest.h>

#include <cmath>

#include "eval/metrics.hpp"
#include "eval/significance.hpp"

using namespace mp::eval;

namespace {

// 68 points, all at (x0 + i, y0) except those set by the test.
Eigen::MatrixXd flatFace(double x0, double y0) {
    Eigen::MatrixXd l(1, 136);
    for (int i = 0; i < 68; ++i) {
        l(0, 2 * i) = x0 + i;
        l(0, 2 * i + 1) = y0;
    }
    return l;
}

}  // namespace

TEST(EvalMetrics, RmsErrorIsRootOfMeanOverFramesAndDimensions) {
    Eigen::MatrixXd a(2, 2), b = Eigen::MatrixXd::Zero(2, 2);
    a << 1, 2, 3, 4;
    EXPECT_DOUBLE_EQ(rmsError(a, b), std::sqrt(30.0 / 4));
    // Pooled over sequences: every entry weighs the same.
    Eigen::MatrixXd c(1, 2);
    c << 5, 5;
    const std::vector<Eigen::MatrixXd> predicted{a, c}, truth{b, Eigen::MatrixXd::Zero(1, 2)};
    EXPECT_DOUBLE_EQ(rmsError(predicted, truth), std::sqrt(80.0 / 6));
    EXPECT_THROW(rmsError(a, Eigen::MatrixXd::Zero(2, 3)), std::invalid_argument);
    EXPECT_THROW(rmsError(std::vector<Eigen::MatrixXd>{a}, {}), std::invalid_argument);
}

TEST(EvalMetrics, RmsDeltaErrorComparesMotion) {
    Eigen::MatrixXd a(3, 1), b(3, 1);
    a << 0, 1, 3;
    b << 7, 7, 7;  // a constant offset would not matter, the motion does
    EXPECT_DOUBLE_EQ(rmsDeltaError(a, b), std::sqrt((1.0 + 4.0) / 2));
    EXPECT_DOUBLE_EQ(rmsDeltaError(a, a.array() + 10.0), 0.0);
    EXPECT_THROW(rmsDeltaError(a.topRows(1), b.topRows(1)), std::invalid_argument);
}

TEST(EvalMetrics, PearsonAgainstHandComputation) {
    Eigen::VectorXd x(4), y(4);
    x << 1, 2, 3, 4;
    y << 1, 3, 2, 4;  // centred: (-1.5,-.5,.5,1.5) . (-1.5,.5,-.5,1.5) = 4; norms^2 = 5, 5
    EXPECT_NEAR(pearson(x, y), 0.8, 1e-15);
    EXPECT_NEAR(pearson(x, -2 * x), -1.0, 1e-15);
    EXPECT_TRUE(std::isnan(pearson(x, Eigen::VectorXd::Constant(4, 3.0))));
    // (0.1 + 0.1 + 0.1) / 3 is not exactly 0.1: constancy must be seen exactly.
    EXPECT_TRUE(std::isnan(pearson(Eigen::Vector3d(1, 2, 4), Eigen::VectorXd::Constant(3, 0.1))));
    EXPECT_THROW(pearson(x, y.head(3)), std::invalid_argument);
}

TEST(EvalMetrics, MouthLandmarkDistanceUsesOnlyMouthPoints) {
    const Eigen::MatrixXd truth = flatFace(10, 20);
    Eigen::MatrixXd pred = truth;
    for (int i = 48; i < 68; ++i) {
        pred(0, 2 * i) += 3;
        pred(0, 2 * i + 1) += 4;  // every mouth point 5 px off
    }
    for (int i = 0; i < 48; ++i) pred(0, 2 * i) += 100;  // ignored
    EXPECT_DOUBLE_EQ(mouthLandmarkDistance(pred, truth), 5.0);
    pred(0, 2 * 60) += 20;  // one point moves further: (3+20, 4) -> sqrt(23^2 + 16)
    EXPECT_NEAR(mouthLandmarkDistance(pred, truth), (19 * 5.0 + std::sqrt(23.0 * 23 + 16)) / 20, 1e-12);
    EXPECT_THROW(mouthLandmarkDistance(pred.leftCols(134), truth.leftCols(134)), std::invalid_argument);
}

TEST(EvalMetrics, MouthOpeningIsInnerLipGapOverInterOcularDistance) {
    Eigen::MatrixXd l = flatFace(0, 0);
    for (int i = 36; i < 42; ++i) l(0, 2 * i) = 100, l(0, 2 * i + 1) = 100;
    for (int i = 42; i < 48; ++i) l(0, 2 * i) = 160, l(0, 2 * i + 1) = 100;  // 60 px apart
    for (int i : {61, 62, 63}) l(0, 2 * i + 1) = 200;
    l(0, 2 * 67 + 1) = 209, l(0, 2 * 66 + 1) = 212, l(0, 2 * 65 + 1) = 215;  // gaps 9, 12, 15
    EXPECT_NEAR(mouthOpening(l)[0], 12.0 / 60.0, 1e-15);
    Eigen::MatrixXd twice(2, 136);
    twice.row(0) = l.row(0);
    twice.row(1) = 2 * l.row(0);  // the face twice as large: same opening
    EXPECT_NEAR(mouthOpening(twice)[1], 12.0 / 60.0, 1e-15);
}

TEST(EvalSignificance, IncompleteBetaAgainstClosedForms) {
    for (double x : {0.0, 0.1, 0.5, 0.93, 1.0}) {
        EXPECT_NEAR(incompleteBetaRegularised(1, 1, x), x, 1e-14);
        EXPECT_NEAR(incompleteBetaRegularised(3, 1, x), x * x * x, 1e-14);
    }
    EXPECT_NEAR(incompleteBetaRegularised(7.5, 7.5, 0.5), 0.5, 1e-14);
    // Integer a, b: a binomial tail. I_0.3(2, 3) = sum_{j=2..4} C(4,j) .3^j .7^(4-j).
    EXPECT_NEAR(incompleteBetaRegularised(2, 3, 0.3), 0.2646 + 0.0756 + 0.0081, 1e-14);
    EXPECT_THROW(incompleteBetaRegularised(0, 1, 0.5), std::invalid_argument);
    EXPECT_THROW(incompleteBetaRegularised(1, 1, 1.5), std::invalid_argument);
}

TEST(EvalSignificance, StudentTAgainstTextbookValues) {
    EXPECT_NEAR(studentTCdf(1, 1), 0.75, 1e-14);           // Cauchy: 1/2 + atan(1)/pi
    EXPECT_NEAR(studentTCdf(0, 5), 0.5, 1e-15);
    EXPECT_NEAR(2 * studentTCdf(-2.0, 10), 0.0734, 5e-5);  // table value, t = 2, df = 10
    EXPECT_NEAR(2 * studentTCdf(-2.228139, 10), 0.05, 1e-6);  // two-sided 5% critical value
    EXPECT_NEAR(2 * studentTCdf(-12.7062, 1), 0.05, 1e-5);
    EXPECT_NEAR(2 * studentTCdf(-1.959964, 1e7), 0.05, 1e-6);  // tends to the normal
    // df = 2 has a closed form: F(t) = 1/2 + t / (2 sqrt(2 + t^2)).
    for (double t : {-3.0, -0.4, 0.7, 5.0}) EXPECT_NEAR(studentTCdf(t, 2), 0.5 + t / (2 * std::sqrt(2 + t * t)), 1e-13);
}

TEST(EvalSignificance, PairedTTestAgainstHandComputation) {
    // d = (1, 2, 4): mean 7/3, sample variance 7/3, se = sqrt(7/9), t = sqrt(7), df = 2,
    // p = 1 - t / sqrt(2 + t^2) = 1 - sqrt(7) / 3.
    const PairedTest r = pairedTTest({2, 3, 7}, {1, 1, 3});
    EXPECT_NEAR(r.statistic, std::sqrt(7.0), 1e-13);
    EXPECT_EQ(r.df, 2);
    EXPECT_NEAR(r.meanDifference, 7.0 / 3, 1e-14);
    EXPECT_NEAR(r.pTwoSided, 1 - std::sqrt(7.0) / 3, 1e-13);
    // Swapping the methods flips the sign, not the p-value.
    EXPECT_NEAR(pairedTTest({1, 1, 3}, {2, 3, 7}).statistic, -std::sqrt(7.0), 1e-13);
    EXPECT_EQ(pairedTTest({1, 2}, {1, 2}).pTwoSided, 1);
    EXPECT_THROW(pairedTTest({1}, {2}), std::invalid_argument);
    EXPECT_THROW(pairedTTest({1, 2}, {2}), std::invalid_argument);
}

TEST(EvalSignificance, WilcoxonExactDistribution) {
    // All 5 differences positive: W+ = 15, P = 2 / 2^5.
    PairedTest r = wilcoxonSignedRank({1, 2, 3, 4, 5}, {0, 0, 0, 0, 0});
    EXPECT_EQ(r.statistic, 15);
    EXPECT_NEAR(r.pTwoSided, 0.0625, 1e-15);
    // A zero difference is dropped.
    EXPECT_NEAR(wilcoxonSignedRank({1, 2, 3, 4, 5, 6}, {0, 0, 0, 0, 0, 6}).pTwoSided, 0.0625, 1e-15);
    // Ranks 1..5 with rank 2 negative: W+ = 13; P(W- <= 2) = |{}, {1}, {2}| / 32, doubled.
    r = wilcoxonSignedRank({1, -2, 3, 4, 5}, {0, 0, 0, 0, 0});
    EXPECT_EQ(r.statistic, 13);
    EXPECT_NEAR(r.pTwoSided, 6.0 / 32, 1e-15);
    // Ties share their mean rank: |d| = (1, 1, 2) -> ranks 1.5, 1.5, 3; W+ = 4.5 of 6.
    // Sign patterns giving |W+ - 3| >= 1.5: W+ in {0, 1.5(x2), 4.5(x2), 6} -> 6 of 8.
    r = wilcoxonSignedRank({1, 1, -2}, {0, 0, 0});
    EXPECT_EQ(r.statistic, 3.0);
    r = wilcoxonSignedRank({1, 1, 2}, {0, 2, 0});
    EXPECT_EQ(r.statistic, 4.5);
    EXPECT_NEAR(r.pTwoSided, 6.0 / 8, 1e-15);
}

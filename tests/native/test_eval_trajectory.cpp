#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "eval/trajectory.hpp"

using namespace mp::eval;

namespace {

TrajectoryTerms randomTerms(int t, int p, std::mt19937_64& rng) {
    std::normal_distribution<double> n(0, 1);
    TrajectoryTerms terms;
    for (int i = 0; i < t; ++i) {
        Eigen::MatrixXd g(2 * p, 2 * p);
        for (int r = 0; r < 2 * p; ++r)
            for (int c = 0; c < 2 * p; ++c) g(r, c) = n(rng);
        // Symmetric positive definite with position-velocity cross terms.
        terms.precision.push_back(g * g.transpose() / (2 * p) + 0.1 * Eigen::MatrixXd::Identity(2 * p, 2 * p));
        Eigen::VectorXd h(2 * p);
        for (int r = 0; r < 2 * p; ++r) h[r] = 3 * n(rng);
        terms.linear.push_back(h);
    }
    return terms;
}

// The same normal equations assembled densely, from o = M z with z stacked.
Eigen::VectorXd denseSolve(const TrajectoryTerms& terms, int p) {
    const int t = int(terms.precision.size());
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(t * p, t * p);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(t * p);
    for (int i = 0; i < t; ++i) {
        Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2 * p, t * p);
        m.block(0, i * p, p, p).setIdentity();  // z_i
        Eigen::MatrixXd w = terms.precision[size_t(i)];
        Eigen::VectorXd lin = terms.linear[size_t(i)];
        if (i > 0) {
            m.block(p, i * p, p, p).setIdentity();  // z_i - z_{i-1}
            m.block(p, (i - 1) * p, p, p) = -Eigen::MatrixXd::Identity(p, p);
        } else {
            w.bottomRows(p).setZero();  // no velocity at frame 0
            w.rightCols(p).setZero();
            lin.tail(p).setZero();
        }
        h += m.transpose() * w * m;
        g += m.transpose() * lin;
    }
    return h.ldlt().solve(g);
}

}  // namespace

TEST(EvalTrajectory, MatchesDenseSolveAndZeroesTheGradient) {
    std::mt19937_64 rng(1);
    const int t = 7, p = 3;
    const TrajectoryTerms terms = randomTerms(t, p, rng);
    const Eigen::MatrixXd z = solveTrajectory(terms);
    ASSERT_EQ(z.rows(), t);
    ASSERT_EQ(z.cols(), p);
    const Eigen::VectorXd ref = denseSolve(terms, p);
    for (int i = 0; i < t; ++i)
        for (int d = 0; d < p; ++d) EXPECT_NEAR(z(i, d), ref[i * p + d], 1e-10);

    // Central differences of the objective: the gradient vanishes at z, and
    // every perturbation raises the objective.
    const double j0 = trajectoryObjective(terms, z), step = 1e-4;
    for (int i = 0; i < t; ++i)
        for (int d = 0; d < p; ++d) {
            Eigen::MatrixXd up = z, down = z;
            up(i, d) += step;
            down(i, d) -= step;
            const double ju = trajectoryObjective(terms, up), jd = trajectoryObjective(terms, down);
            EXPECT_NEAR((ju - jd) / (2 * step), 0, 1e-6);
            EXPECT_GT(ju, j0);
            EXPECT_GT(jd, j0);
        }
}

TEST(EvalTrajectory, VelocityTermsTradeOffPositionAgainstMotion) {
    // One dimension: targets alternate 0, 1, 0, 1 with unit position weight.
    const int t = 8;
    auto terms = [&](double velocityWeight) {
        TrajectoryTerms r;
        for (int i = 0; i < t; ++i) {
            Eigen::Matrix2d w;
            w << 1, 0, 0, velocityWeight;
            r.precision.push_back(w);
            r.linear.push_back(Eigen::Vector2d(i % 2, 0));  // velocity target 0
        }
        return r;
    };
    // No velocity weight: each frame sits on its target.
    const Eigen::MatrixXd free = solveTrajectory(terms(0));
    for (int i = 0; i < t; ++i) EXPECT_NEAR(free(i, 0), i % 2, 1e-12);
    // Heavy velocity weight: nearly constant, near the mean target 1/2.
    const Eigen::MatrixXd stiff = solveTrajectory(terms(1e4));
    EXPECT_LT(stiff.maxCoeff() - stiff.minCoeff(), 1e-2);
    EXPECT_NEAR(stiff.mean(), 0.5, 1e-2);
}

TEST(EvalTrajectory, RejectsBadInput) {
    TrajectoryTerms empty;
    EXPECT_THROW(solveTrajectory(empty), std::invalid_argument);
    TrajectoryTerms zero;
    zero.precision.assign(3, Eigen::Matrix2d::Zero());
    zero.linear.assign(3, Eigen::Vector2d::Zero());
    EXPECT_THROW(solveTrajectory(zero), std::runtime_error);
    TrajectoryTerms ragged = zero;
    ragged.linear.pop_back();
    EXPECT_THROW(solveTrajectory(ragged), std::invalid_argument);
}

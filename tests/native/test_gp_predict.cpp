// GP regression and prediction, the predictive density gradient, the GPDM
// dynamics prior, the MLP back-constraint and Viterbi.
#include <gtest/gtest.h>

#include <cmath>

#include "gp/dynamics.hpp"
#include "gp/optimize.hpp"
#include "gp/predictor.hpp"
#include "gp_fd_check.hpp"
#include "io/container.hpp"

using namespace mp::gp;
using mp::test::fdMaxError;
using mp::test::randomMatrix;
using mp::test::flat;
using mp::test::unflat;

TEST(GpRegression, ExactGpRecoversAKnownFunction) {
    // y = sin(3x) + 0.5 x with noise sd 0.05 on 40 points of [-2, 2]; hyperparameters by maximum likelihood.
    const int N = 40;
    Mat X(N, 1), Y(N, 1);
    const Mat noise = randomMatrix(N, 1, 7, 0.05);
    for (int i = 0; i < N; ++i) {
        X(i, 0) = -2.0 + 4.0 * i / (N - 1);
        Y(i, 0) = std::sin(3.0 * X(i, 0)) + 0.5 * X(i, 0) + noise(i, 0);
    }
    Kernel k;
    k.addRbf(1, false, 1.0, 1.0).addBias(0.1);
    const Objective negLik = [&](const Vec& th, Vec& g) {
        Kernel kk = k;
        kk.setParams(th.head(kk.numParams()));
        GpGradient gr;
        const double L = gpLogLikelihood(kk, th[th.size() - 1], X, Y, Approx::Exact, Mat(), &gr);
        g << -gr.dKernel, -gr.dLogBeta;
        return -L;
    };
    Vec th0(k.numParams() + 1);
    th0 << k.params(), std::log(10.0);
    OptimizeOptions opt;
    opt.maxIterations = 200;
    const OptimizeResult r = minimize(negLik, th0, opt);
    k.setParams(r.x.head(k.numParams()));
    EXPECT_NEAR(std::exp(-0.5 * r.x[r.x.size() - 1]), 0.05, 0.03);  // learnt noise sd
    const GpPredictor p = GpPredictor::make(k, r.x[r.x.size() - 1], X, Y, Approx::Exact, Mat(), Eigen::RowVectorXd::Zero(1));
    PredictorWorkspace ws(p);
    double worst = 0.0;
    Eigen::RowVectorXd x(1), mean(1);
    for (double t = -1.9; t <= 1.9; t += 0.01) {
        x[0] = t;
        const double var = gpPredict(p, x, mean, ws);
        worst = std::max(worst, std::abs(mean[0] - (std::sin(3 * t) + 0.5 * t)));
        EXPECT_GT(var, 0.0);
    }
    EXPECT_LT(worst, 0.06);
    // Far from the data the variance returns to the prior's.
    x[0] = 10.0;
    EXPECT_GT(gpPredict(p, x, mean, ws), 0.9 * k.diagAt(x));
}

class PredictorCase : public ::testing::TestWithParam<Approx> {};

TEST_P(PredictorCase, PredictiveDensityGradientMatchesFiniteDifferences) {
    const int N = 20, q = 3, D = 4;
    const Mat X = randomMatrix(N, q, 1), Y = randomMatrix(N, D, 2), Xu = randomMatrix(6, q, 3);
    Kernel k;
    k.addRbf(q, true, 1.2, 0.6).addLinear(q, true, 0.3).addBias(0.1).addWhite(0.01);
    const GpPredictor p = GpPredictor::make(k, std::log(15.0), X, Y, GetParam(), Xu, randomMatrix(1, D, 4));
    PredictorWorkspace ws(p);
    const Eigen::RowVectorXd x0 = randomMatrix(1, q, 5), y0 = randomMatrix(1, D, 6);
    Eigen::RowVectorXd dx = Eigen::RowVectorXd::Zero(q), dy = Eigen::RowVectorXd::Zero(D);
    RowRef rdx(dx), rdy(dy);
    gpPredictiveLogDensity(p, x0, y0, &rdx, &rdy, ws);
    EXPECT_LT(fdMaxError([&](const Vec& v) { return gpPredictiveLogDensity(p, v.transpose(), y0, nullptr, nullptr, ws); },
                         x0.transpose(), dx.transpose()),
              1e-6);
    EXPECT_LT(fdMaxError([&](const Vec& v) { return gpPredictiveLogDensity(p, x0, v.transpose(), nullptr, nullptr, ws); },
                         y0.transpose(), dy.transpose()),
              1e-6);
    // The single-point kernel row equals the batch kernel.
    Eigen::RowVectorXd row(p.numSupport());
    k.crossRow(x0, p.support, row);
    EXPECT_LT((row - k.cross(x0, p.support)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST_P(PredictorCase, SparseMeanMatchesExactWithInducingPointsAtTheData) {
    const int N = 12, q = 2;
    const Mat X = randomMatrix(N, q, 8), Y = randomMatrix(N, 2, 9);
    Kernel k;
    k.addRbf(q, true, 1.0, 0.7).addBias(0.1);
    const GpPredictor exact = GpPredictor::make(k, std::log(20.0), X, Y, Approx::Exact, Mat(), Eigen::RowVectorXd::Zero(2));
    const GpPredictor other = GpPredictor::make(k, std::log(20.0), X, Y, GetParam(), X, Eigen::RowVectorXd::Zero(2));
    PredictorWorkspace we(exact), wo(other);
    Eigen::RowVectorXd me(2), mo(2);
    for (int i = 0; i < 5; ++i) {
        const Eigen::RowVectorXd x = randomMatrix(1, q, 100 + i);
        const double ve = gpPredict(exact, x, me, we), vo = gpPredict(other, x, mo, wo);
        EXPECT_LT((me - mo).cwiseAbs().maxCoeff(), 1e-3);
        EXPECT_NEAR(ve, vo, 1e-3);
    }
}

INSTANTIATE_TEST_SUITE_P(AllApproximations, PredictorCase, ::testing::Values(Approx::Exact, Approx::Dtc, Approx::Fitc),
                         [](const auto& info) { return std::string(approxName(info.param)); });

TEST(GpPredictorIo, SaveLoadKeepsPredictions) {
    const Mat X = randomMatrix(30, 2, 1), Y = randomMatrix(30, 3, 2);
    Kernel k;
    k.addRbf(2, true).addBias(0.1);
    const GpPredictor p = GpPredictor::make(k, std::log(10.0), X, Y, Approx::Fitc, X.topRows(8), randomMatrix(1, 3, 3));
    mp::io::Container c("test");
    p.save(c, "p/");
    const std::vector<uint8_t> bytes = c.serialize();
    const GpPredictor l = GpPredictor::load(mp::io::Container::parse(bytes.data(), bytes.size()), "p/");
    PredictorWorkspace wp(p), wl(l);
    Eigen::RowVectorXd a(3), b(3);
    const Eigen::RowVectorXd x = randomMatrix(1, 2, 4);
    EXPECT_NEAR(gpPredict(p, x, a, wp), gpPredict(l, x, b, wl), 1e-4);
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-4);
    mp::io::Container bad("test");
    p.save(bad, "p/");
    bad.putMatrix("p/alpha", Eigen::MatrixXf::Zero(3, 3));
    EXPECT_THROW(GpPredictor::load(bad, "p/"), mp::io::FormatError);
}

TEST(GpDynamics, PriorGradientMatchesFiniteDifferencesAndNeverCrossesSequences) {
    const int q = 2;
    const std::vector<SequenceSpan> spans = {{0, 5}, {5, 1}, {6, 4}};
    const Transitions tr = makeTransitions(spans, 10);
    ASSERT_EQ(tr.from.size(), 7u);  // 4 + 0 + 3 transitions
    for (size_t i = 0; i < tr.from.size(); ++i) {
        EXPECT_EQ(tr.to[i], tr.from[i] + 1);
        EXPECT_NE(tr.to[i], 5);  // frame 5 starts a sequence: never a target
        EXPECT_NE(tr.to[i], 6);
    }
    const Mat X = randomMatrix(10, q, 3);
    const Mat Xu = randomMatrix(3, q, 4);
    Kernel k;
    k.addRbf(q, false, 1.0, 1.0).addLinear(q, false, 0.5).addBias(0.1);
    for (Approx a : {Approx::Exact, Approx::Dtc, Approx::Fitc}) {
        Mat dX = Mat::Zero(10, q);
        GpGradient g;
        dynamicsLogPrior(k, std::log(50.0), X, tr, a, Xu, &dX, &g);
        auto L = [&](const Kernel& kk, const Mat& x, const Mat& u) {
            return dynamicsLogPrior(kk, std::log(50.0), x, tr, a, u, nullptr, nullptr);
        };
        EXPECT_LT(fdMaxError([&](const Vec& v) { return L(k, unflat(v, 10, q), Xu); }, flat(X), flat(dX)), 1e-6)
            << approxName(a);
        Kernel kk = k;
        EXPECT_LT(fdMaxError([&](const Vec& v) { kk.setParams(v); return L(kk, X, Xu); }, k.params(), g.dKernel), 1e-6);
        if (a != Approx::Exact) {
            EXPECT_LT(fdMaxError([&](const Vec& v) { return L(k, X, unflat(v, 3, q)); }, flat(Xu), flat(g.dXu)), 1e-6);
        }
    }
    EXPECT_THROW(makeTransitions({{0, 5}, {4, 3}}, 10), std::invalid_argument);
    EXPECT_THROW(makeTransitions({{0, 11}}, 10), std::invalid_argument);
    EXPECT_THROW(makeTransitions({{0, 0}}, 10), std::invalid_argument);
}

TEST(GpDynamics, PriorIsTheGpOfWithinSequencePairsPlusFirstPointPriors) {
    // Independent reference built by hand: sequences {0,1,2} and {3,4,5}; the
    // pair (2 -> 3) across the boundary must not appear.
    Kernel k;
    k.addRbf(1, false).addLinear(1, false).addBias(0.1);
    Mat X(6, 1);
    X << 0.1, 0.25, 0.3, 2.0, 2.1, 2.4;
    Mat Xin(4, 1), Xout(4, 1);
    Xin << 0.1, 0.25, 2.0, 2.1;
    Xout << 0.25, 0.3, 2.1, 2.4;
    const double ref = gpLogLikelihood(k, 3.0, Xin, Xout, Approx::Exact, Mat(), nullptr) -
                       0.5 * (0.1 * 0.1 + 2.0 * 2.0) - std::log(2.0 * M_PI);
    const Transitions two = makeTransitions({{3, 3}, {0, 3}}, 6);  // order of spans does not matter
    EXPECT_NEAR(dynamicsLogPrior(k, 3.0, X, two, Approx::Exact, Mat(), nullptr, nullptr), ref, 1e-10);
    const Transitions one = makeTransitions({{0, 6}}, 6);
    EXPECT_GT(std::abs(dynamicsLogPrior(k, 3.0, X, one, Approx::Exact, Mat(), nullptr, nullptr) - ref), 1e-3);
}


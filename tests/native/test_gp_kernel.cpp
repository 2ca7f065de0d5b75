// Kernels and GP likelihoods: every analytic gradient against finite differences,
// plus exact regression and the sparse == exact limit.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>

#include "gp/gp_likelihood.hpp"
#include "gp/kernel.hpp"
#include "gp_fd_check.hpp"
#include "io/container.hpp"

using namespace mp::gp;
using mp::test::fdMaxError;
using mp::test::randomMatrix;
using mp::test::flat;
using mp::test::unflat;

namespace {


Kernel fullKernel(int q) {
    Kernel k;
    k.addRbf(q, true, 1.3, 0.7).addLinear(q, true, 0.4).addBias(0.2).addWhite(0.05);
    Vec p = k.params();
    for (int i = 0; i < p.size(); ++i) p[i] += 0.1 * std::sin(1.0 + i);  // distinct ARD values
    k.setParams(p);
    return k;
}

// A scalar of K with a fixed random weighting R: L = sum(R o K), so dL/dK = R.
constexpr double kTol = 1e-6;

}  // namespace

TEST(GpKernel, EveryTermGradientMatchesFiniteDifferences) {
    const int q = 3;
    const Mat A = randomMatrix(6, q, 1), B = randomMatrix(4, q, 2);
    const Mat R = randomMatrix(6, 4, 3), Rs = randomMatrix(6, 6, 4);
    const Vec rd = randomMatrix(6, 1, 5);
    std::vector<Kernel> kernels;
    kernels.push_back(Kernel().addRbf(q, true, 1.5, 0.8));
    kernels.push_back(Kernel().addRbf(q, false, 0.9, 1.2));
    kernels.push_back(Kernel().addLinear(q, true, 0.5));
    kernels.push_back(Kernel().addLinear(q, false, 0.5));
    kernels.push_back(Kernel().addRbf(q, false, 1.0).addBias(0.3));
    kernels.push_back(fullKernel(q));
    for (Kernel& k : kernels) {
        Vec p0 = k.params();
        for (int i = 0; i < p0.size(); ++i) p0[i] += 0.05 * (i + 1);
        k.setParams(p0);
        // Cross covariance: hyperparameters, first and second argument.
        Vec dP = Vec::Zero(k.numParams());
        Mat dA = Mat::Zero(A.rows(), q), dB = Mat::Zero(B.rows(), q);
        k.crossGrad(A, B, R, &dP, &dA, &dB);
        Kernel kk = k;
        EXPECT_LT(fdMaxError([&](const Vec& p) { kk.setParams(p); return kk.cross(A, B).cwiseProduct(R).sum(); },
                             p0, dP), kTol);
        EXPECT_LT(fdMaxError([&](const Vec& a) { return k.cross(unflat(a, 6, q), B).cwiseProduct(R).sum(); },
                             flat(A), flat(dA)), kTol);
        EXPECT_LT(fdMaxError([&](const Vec& b) { return k.cross(A, unflat(b, 4, q)).cwiseProduct(R).sum(); },
                             flat(B), flat(dB)), kTol);
        // Symmetric K(A, A) with white noise.
        dP.setZero();
        dA.setZero();
        k.symGrad(A, Rs, &dP, &dA);
        EXPECT_LT(fdMaxError([&](const Vec& p) { kk.setParams(p); return kk.sym(A).cwiseProduct(Rs).sum(); }, p0, dP),
                  kTol);
        EXPECT_LT(fdMaxError([&](const Vec& a) { return k.sym(unflat(a, 6, q)).cwiseProduct(Rs).sum(); }, flat(A),
                             flat(dA)),
                  kTol);
        // Diagonal.
        dP.setZero();
        dA.setZero();
        k.diagGrad(A, rd, &dP, &dA);
        EXPECT_LT(fdMaxError([&](const Vec& p) { kk.setParams(p); return kk.diag(A).dot(rd); }, p0, dP), kTol);
        EXPECT_LT(fdMaxError([&](const Vec& a) { return k.diag(unflat(a, 6, q)).dot(rd); }, flat(A), flat(dA)), kTol);
        EXPECT_NEAR((k.sym(A).diagonal() - k.diag(A)).norm(), 0.0, 1e-12);
        EXPECT_NEAR(k.diagAt(A.row(2)), k.diag(A)[2], 1e-12);
    }
}

TEST(GpKernel, RbfValuesMatchTheDefinition) {
    Kernel k;
    k.addRbf(2, true, 2.0, 1.0);
    Vec p = k.params();
    p[2] = std::log(4.0);  // inverse width of dimension 1
    k.setParams(p);
    Mat a(1, 2), b(1, 2);
    a << 0.5, -1.0;
    b << 1.5, 0.0;
    const double expected = 2.0 * std::exp(-0.5 * (1.0 * 1.0 + 4.0 * 1.0));
    EXPECT_NEAR(k.cross(a, b)(0, 0), expected, 1e-14);
}

TEST(GpKernel, BadInputIsRejected) {
    Kernel k;
    k.addRbf(3, true);
    EXPECT_THROW(k.cross(Mat::Zero(2, 2), Mat::Zero(2, 3)), std::invalid_argument);
    EXPECT_THROW(k.addLinear(2, false), std::invalid_argument);
    EXPECT_THROW(k.setParams(Vec::Zero(2)), std::invalid_argument);
    EXPECT_THROW(Kernel().addBias(-1.0), std::invalid_argument);
}

TEST(GpKernel, SaveLoadRoundTrip) {
    const Kernel k = fullKernel(3);
    mp::io::Container c("test");
    k.save(c, "k/");
    const mp::io::Container back = mp::io::Container::parse(c.serialize().data(), c.serialize().size());
    const Kernel l = Kernel::load(back, "k/");
    const Mat A = randomMatrix(5, 3, 9);
    EXPECT_LT((k.sym(A) - l.sym(A)).cwiseAbs().maxCoeff(), 1e-5);
}

// ---- Likelihoods ---------------------------------------------------------

namespace {
struct LikCase {
    Approx approx;
    const char* name;
};

double lik(const Kernel& k, double lb, const Mat& X, const Mat& Y, Approx a, const Mat& Xu) {
    return gpLogLikelihood(k, lb, X, Y, a, Xu, nullptr);
}
}  // namespace

class GpLikelihood : public ::testing::TestWithParam<Approx> {};

TEST_P(GpLikelihood, GradientsMatchFiniteDifferences) {
    const Approx a = GetParam();
    const int N = 12, q = 2, D = 3, M = 5;
    const Mat X = randomMatrix(N, q, 11), Y = randomMatrix(N, D, 12), Xu = randomMatrix(M, q, 13);
    Kernel k = fullKernel(q);
    const double lb = std::log(20.0);
    GpGradient g;
    const double L = gpLogLikelihood(k, lb, X, Y, a, Xu, &g, true);
    EXPECT_TRUE(std::isfinite(L));
    EXPECT_LT(fdMaxError([&](const Vec& x) { return lik(k, lb, unflat(x, N, q), Y, a, Xu); }, flat(X), flat(g.dX)),
              1e-5);
    EXPECT_LT(fdMaxError([&](const Vec& y) { return lik(k, lb, X, unflat(y, N, D), a, Xu); }, flat(Y), flat(g.dY)),
              1e-5);
    Kernel kk = k;
    EXPECT_LT(fdMaxError([&](const Vec& p) { kk.setParams(p); return lik(kk, lb, X, Y, a, Xu); }, k.params(),
                         g.dKernel),
              1e-5);
    EXPECT_LT(fdMaxError([&](const Vec& b) { return lik(k, b[0], X, Y, a, Xu); }, Vec::Constant(1, lb),
                         Vec::Constant(1, g.dLogBeta)),
              1e-5);
    if (a != Approx::Exact) {
        EXPECT_LT(fdMaxError([&](const Vec& u) { return lik(k, lb, X, Y, a, unflat(u, M, q)); }, flat(Xu),
                             flat(g.dXu)),
                  1e-5);
    }
}

INSTANTIATE_TEST_SUITE_P(AllApproximations, GpLikelihood,
                         ::testing::Values(Approx::Exact, Approx::Dtc, Approx::Fitc),
                         [](const auto& info) { return std::string(approxName(info.param)); });

TEST(GpLikelihoodValue, ExactMatchesDenseGaussianDensity) {
    const int N = 7, D = 2;
    const Mat X = randomMatrix(N, 2, 21), Y = randomMatrix(N, D, 22);
    Kernel k;
    k.addRbf(2, false, 1.0, 0.5).addBias(0.1);
    const double lb = std::log(10.0);
    Mat K = k.sym(X);
    K.diagonal().array() += 0.1;
    // Independent reference: sum over outputs of log N(y_d | 0, K) via the inverse and determinant.
    const Mat Kinv = K.inverse();
    double ref = 0.0;
    for (int d = 0; d < D; ++d)
        ref += -0.5 * Y.col(d).dot(Kinv * Y.col(d)) - 0.5 * std::log(K.determinant()) - 0.5 * N * std::log(2 * M_PI);
    EXPECT_NEAR(gpLogLikelihood(k, lb, X, Y, Approx::Exact, Mat(), nullptr), ref, 1e-9);
}

TEST(GpLikelihoodValue, SparseWithInducingPointsAtTheDataEqualsExact) {
    const int N = 15;
    const Mat X = randomMatrix(N, 2, 31), Y = randomMatrix(N, 3, 32);
    Kernel k;
    k.addRbf(2, true, 1.0, 0.8).addBias(0.1);
    const double lb = std::log(30.0);
    const double exact = gpLogLikelihood(k, lb, X, Y, Approx::Exact, Mat(), nullptr);
    // Equal up to the effect of the 1e-6 jitter on K_uu.
    EXPECT_NEAR(gpLogLikelihood(k, lb, X, Y, Approx::Dtc, X, nullptr), exact, 1e-4 * std::abs(exact));
    EXPECT_NEAR(gpLogLikelihood(k, lb, X, Y, Approx::Fitc, X, nullptr), exact, 1e-4 * std::abs(exact));
    // With fewer inducing points the approximations differ from exact.
    EXPECT_GT(std::abs(gpLogLikelihood(k, lb, X, Y, Approx::Dtc, X.topRows(3), nullptr) - exact), 1.0);
}

TEST(GpLikelihoodValue, ShapeErrorsAreReported) {
    Kernel k;
    k.addRbf(2, false);
    EXPECT_THROW(gpLogLikelihood(k, 0.0, Mat::Zero(3, 2), Mat::Zero(4, 1), Approx::Exact, Mat(), nullptr),
                 std::invalid_argument);
    EXPECT_THROW(gpLogLikelihood(k, 0.0, Mat::Zero(3, 2), Mat::Zero(3, 1), Approx::Fitc, Mat(), nullptr),
                 std::invalid_argument);
    EXPECT_THROW(parseApprox("sparse"), std::invalid_argument);
}

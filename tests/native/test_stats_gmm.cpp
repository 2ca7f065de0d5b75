// The diagonal-covariance GMM: EM recovers a known mixture from samples, the
// log-likelihood equals the density written out directly (also where a
// direct double computation underflows), the variance floor, and loading
// refuses malformed files naming the array.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/random.hpp"
#include "io/container.hpp"
#include "stats/gmm.hpp"

namespace {

using mp::stats::DiagonalGmm;
using mp::stats::GmmOptions;

// Three well-separated components in 3-D with unequal weights and spreads.
DiagonalGmm knownMixture() {
    Eigen::VectorXf w(3);
    w << 0.5f, 0.3f, 0.2f;
    Eigen::MatrixXf mu(3, 3), var(3, 3);
    mu << 0, 0, 0, 6, -4, 2, -5, 5, 8;
    var << 1, 0.25, 2, 0.5, 1.5, 1, 3, 0.3, 0.6;
    return DiagonalGmm(w, mu, var);
}

Eigen::MatrixXf sample(const DiagonalGmm& g, int n, uint64_t seed) {
    mp::Rng rng(seed);
    Eigen::MatrixXf x(n, g.dim());
    for (int i = 0; i < n; ++i) {
        double u = rng.uniform();
        int m = 0;
        while (m + 1 < g.components() && u >= g.weights()[m]) u -= g.weights()[m++];
        for (int d = 0; d < g.dim(); ++d)
            x(i, d) = static_cast<float>(g.means()(m, d) + std::sqrt(g.variances()(m, d)) * rng.normal());
    }
    return x;
}

TEST(Gmm, EmRecoversAKnownMixtureFromSamples) {
    const DiagonalGmm truth = knownMixture();
    const Eigen::MatrixXf x = sample(truth, 20000, 7);
    GmmOptions o;
    o.components = 3;
    o.seed = 3;
    const DiagonalGmm fit = DiagonalGmm::fit(x, o);
    ASSERT_EQ(fit.components(), 3);
    ASSERT_EQ(fit.dim(), 3);
    for (int m = 0; m < 3; ++m) {
        // The fitted component nearest to true component m.
        Eigen::Index j;
        (fit.means().rowwise() - truth.means().row(m)).rowwise().norm().minCoeff(&j);
        SCOPED_TRACE("component " + std::to_string(m));
        EXPECT_NEAR(fit.weights()[j], truth.weights()[m], 0.015);
        EXPECT_LT((fit.means().row(j) - truth.means().row(m)).cwiseAbs().maxCoeff(), 0.06f);
        EXPECT_LT((fit.variances().row(j).array() / truth.variances().row(m).array() - 1.0f).abs().maxCoeff(), 0.08f);
    }
    // It explains the data as well as the truth does (not worse, barely better).
    const double fitLl = fit.logLikelihoods(x).mean(), trueLl = truth.logLikelihoods(x).mean();
    EXPECT_GT(fitLl, trueLl - 1e-6);
    EXPECT_LT(fitLl, trueLl + 0.01);
    // Deterministic for a seed.
    EXPECT_EQ(DiagonalGmm::fit(x, o).means(), fit.means());
}

// log sum_m w_m prod_d N(x_d; mu_md, var_md), in long double without logs.
long double directLogDensity(const DiagonalGmm& g, const float* x) {
    long double p = 0.0L;
    for (int m = 0; m < g.components(); ++m) {
        long double q = g.weights()[m];
        for (int d = 0; d < g.dim(); ++d) {
            const long double v = g.variances()(m, d), e = static_cast<long double>(x[d]) - g.means()(m, d);
            q *= std::exp(-e * e / (2.0L * v)) / std::sqrt(2.0L * 3.14159265358979323846264L * v);
        }
        p += q;
    }
    return std::log(p);
}

TEST(Gmm, LogLikelihoodEqualsTheDensityWrittenOut) {
    const DiagonalGmm g = knownMixture();
    mp::Rng rng(11);
    Eigen::MatrixXf x(200, 3);
    for (int i = 0; i < x.rows(); ++i)
        for (int d = 0; d < 3; ++d) x(i, d) = static_cast<float>(12.0 * rng.uniform() - 6.0);
    const Eigen::VectorXd batch = g.logLikelihoods(x);
    for (int i = 0; i < x.rows(); ++i) {
        const Eigen::RowVector3f row = x.row(i);
        const double ours = g.logLikelihood(row.data());
        EXPECT_NEAR(ours, static_cast<double>(directLogDensity(g, row.data())), 1e-9 * std::max(1.0, std::abs(ours)));
        EXPECT_EQ(batch[i], ours);
    }
    // Far out every component's density underflows a double (the largest is
    // about exp(-5600)), yet the log-likelihood is finite and right.
    const Eigen::RowVector3f far(60.0f, -60.0f, 60.0f);
    const long double direct = directLogDensity(g, far.data());
    ASSERT_LT(direct, -1500.0L);
    EXPECT_NEAR(g.logLikelihood(far.data()), static_cast<double>(direct), 1e-9 * std::abs(static_cast<double>(direct)));
}

TEST(Gmm, VarianceFloorKeepsAConstantDimensionUsable) {
    Eigen::MatrixXf x = sample(knownMixture(), 3000, 5);
    x.col(1).setConstant(2.0f);
    GmmOptions o;
    o.components = 3;
    const DiagonalGmm g = DiagonalGmm::fit(x, o);
    EXPECT_TRUE((g.variances().col(1).array() > 0.0f).all());
    EXPECT_TRUE((g.variances().col(1).array() < 1e-6f).all());
    // Elsewhere the floor (1% of the data's variance) binds nowhere here.
    const Eigen::RowVectorXf dataVar = (x.rowwise() - x.colwise().mean()).array().square().colwise().mean();
    EXPECT_TRUE((g.variances().col(0).array() > 0.02f * dataVar[0]).all());
    EXPECT_TRUE(g.logLikelihoods(x).allFinite());
    EXPECT_THROW(DiagonalGmm::fit(x.topRows(2), o), std::invalid_argument);
}

mp::io::Container reparsed(const mp::io::Container& c) {
    const auto bytes = c.serialize();
    return mp::io::Container::parse(bytes.data(), bytes.size());
}

void expectRefused(const mp::io::Container& c, const std::string& field) {
    try {
        DiagonalGmm::load(reparsed(c), "vtln/gmm");
        ADD_FAILURE() << "accepted a file with bad " << field;
    } catch (const mp::io::FormatError& e) {
        EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
}

TEST(Gmm, SavesLoadsAndRefusesMalformedFilesNamingTheArray) {
    const DiagonalGmm g = knownMixture();
    mp::io::Container box("test");
    g.save(box, "vtln/gmm");
    const DiagonalGmm r = DiagonalGmm::load(reparsed(box), "vtln/gmm");
    EXPECT_EQ(r.weights(), g.weights());
    EXPECT_EQ(r.means(), g.means());
    EXPECT_EQ(r.variances(), g.variances());
    const Eigen::RowVector3f x(1.0f, -2.0f, 3.0f);
    EXPECT_EQ(r.logLikelihood(x.data()), g.logLikelihood(x.data()));

    const auto with = [&](const char* name, const Eigen::MatrixXf& m) {
        mp::io::Container c = box;
        if (m.cols() == 1 && std::string(name) == "weights")
            c.putVector(std::string("vtln/gmm/") + name, m.col(0));
        else
            c.putMatrix(std::string("vtln/gmm/") + name, m);
        return c;
    };
    Eigen::MatrixXf mu = g.means(), var = g.variances();
    expectRefused(with("means", mu.topRows(2)), "vtln/gmm/means");
    expectRefused(with("variances", var.leftCols(2)), "vtln/gmm/variances");
    mu(1, 2) = NAN;
    expectRefused(with("means", mu), "'vtln/gmm/means' element");
    var(2, 0) = -1.0f;
    expectRefused(with("variances", var), "vtln/gmm/variances: entry (2, 0)");
    Eigen::VectorXf w = g.weights();
    w[0] = 0.9f;
    expectRefused(with("weights", w), "vtln/gmm/weights: they sum to");
    w[0] = 0.0f;
    expectRefused(with("weights", w), "vtln/gmm/weights: entry 0");
    expectRefused(with("weights", Eigen::MatrixXf::Constant(3, 2, 0.2f)), "'vtln/gmm/weights' is 3 x 2: expected a 1-D array");
    mp::io::Container missing("test");
    g.save(missing, "other");
    expectRefused(missing, "vtln/gmm/weights");
    mp::io::Container huge = box;
    huge.putMatrix("vtln/gmm/means", Eigen::MatrixXf::Zero(3, 5000));
    expectRefused(huge, "'vtln/gmm/means' has 5000 columns");
}

}  // namespace

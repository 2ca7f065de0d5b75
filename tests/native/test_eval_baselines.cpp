#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "eval/baselines.hpp"
#include "eval/features.hpp"
#include "eval/model_selection.hpp"

using namespace mp::eval;

namespace {

Eigen::MatrixXd gaussianMatrix(int rows, int cols, std::mt19937_64& rng, double sigma = 1) {
    std::normal_distribution<double> n(0, sigma);
    Eigen::MatrixXd m(rows, cols);
    for (int i = 0; i < rows; ++i)
        for (int j = 0; j < cols; ++j) m(i, j) = n(rng);
    return m;
}

// Audio sequences and visual = a fixed linear map of the audio + noise.
struct LinearData {
    std::vector<Eigen::MatrixXd> audio, visual;
    LinearData(int sequences, double noise, uint64_t seed) {
        std::mt19937_64 rng(seed);
        const Eigen::MatrixXd w = gaussianMatrix(4, 2, rng);
        for (int s = 0; s < sequences; ++s) {
            audio.push_back(gaussianMatrix(30, 4, rng, 2) .array() + 5.0);
            visual.push_back((audio.back() * w).array() + 1.0);
            visual.back() += gaussianMatrix(30, 2, rng, noise);
        }
    }
};

}  // namespace

TEST(EvalBaselines, RidgeMatchesTheClosedForm) {
    const LinearData d(3, 0.5, 1);
    RidgeRegression::Options o;
    o.before = 1, o.after = 2, o.lambda = 0.3;
    RidgeRegression ridge(o);
    ridge.train(d.audio, d.visual);

    // Independent closed form: standardise by the pooled mean / population sd,
    // stack frames t-1..t+2 (clamped), solve the augmented normal equations
    // [X'X/N + lambda I, X'1/N; 1'X/N, 1] [W; b] = [X'Y/N; 1'Y/N].
    Eigen::MatrixXd all(90, 4);
    for (int s = 0; s < 3; ++s) all.middleRows(30 * s, 30) = d.audio[size_t(s)];
    const Eigen::RowVectorXd mean = all.colwise().mean();
    const Eigen::RowVectorXd sd = ((all.rowwise() - mean).array().square().colwise().mean()).sqrt();
    Eigen::MatrixXd x(90, 17), y(90, 2);
    for (int s = 0; s < 3; ++s)
        for (int t = 0; t < 30; ++t) {
            for (int k = 0; k < 4; ++k) {
                const int src = std::min(29, std::max(0, t - 1 + k));
                x.block(30 * s + t, 4 * k, 1, 4) = (d.audio[size_t(s)].row(src) - mean).array() / sd.array();
            }
            x(30 * s + t, 16) = 1;
            y.row(30 * s + t) = d.visual[size_t(s)].row(t);
        }
    Eigen::MatrixXd lhs = x.transpose() * x / 90.0;
    lhs.diagonal().head(16).array() += o.lambda;
    const Eigen::MatrixXd wb = lhs.ldlt().solve(x.transpose() * y / 90.0);
    EXPECT_LT((ridge.map().weights() - wb.topRows(16)).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((ridge.map().intercept() - wb.row(16)).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((ridge.predict(d.audio[1]) - x.middleRows(30, 30) * wb).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(EvalBaselines, UnpenalisedRegressionIsExactOnLinearData) {
    const LinearData d(2, 0, 2);
    RidgeRegression::Options o;
    o.before = 0, o.after = 0, o.lambda = 0;
    RidgeRegression ridge(o);
    ridge.train(d.audio, d.visual);
    EXPECT_LT((ridge.predict(d.audio[0]) - d.visual[0]).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(EvalBaselines, EnergyRegressionFollowsLoudness) {
    std::mt19937_64 rng(3);
    Eigen::MatrixXd audio = gaussianMatrix(50, 13, rng);
    Eigen::MatrixXd visual(50, 2);
    visual.col(0) = 2 * audio.col(0).array() + 1;  // mouth opens with c0
    visual.col(1) = -audio.col(0);
    EnergyRegression::Options c0;
    c0.energyColumn = 0;
    EnergyRegression energy(c0);
    energy.train({audio}, {visual});
    EXPECT_LT((energy.predict(audio) - visual).cwiseAbs().maxCoeff(), 1e-8);
    // Only c0 matters: the other coefficients change nothing.
    Eigen::MatrixXd other = audio;
    other.rightCols(12).setZero();
    EXPECT_LT((energy.predict(other) - energy.predict(audio)).cwiseAbs().maxCoeff(), 1e-12);
    EnergyRegression::Options bad;
    bad.energyColumn = 20;
    EnergyRegression wrongColumn(bad);
    EXPECT_THROW(wrongColumn.train({audio}, {visual}), std::invalid_argument);

    // By default loudness is the mean of the columns (log-mel bands): a
    // mouth that opens with it is followed, whatever the spectral shape.
    Eigen::VectorXd loudness = audio.rowwise().mean();
    Eigen::MatrixXd opening(50, 1);
    opening.col(0) = 3 * loudness.array() - 2;
    EnergyRegression byMean;
    byMean.train({audio}, {opening});
    EXPECT_LT((byMean.predict(audio) - opening).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(EvalBaselines, MeanFaceAndNearestNeighbour) {
    std::mt19937_64 rng(4);
    const Eigen::MatrixXd audio = gaussianMatrix(40, 3, rng), visual = gaussianMatrix(40, 2, rng);
    MeanFace mean;
    mean.train({audio}, {visual});
    const Eigen::MatrixXd m = mean.predict(audio.topRows(5));
    EXPECT_LT((m.rowwise() - visual.colwise().mean()).cwiseAbs().maxCoeff(), 1e-15);

    NearestNeighbour::Options o;
    o.k = 1;
    NearestNeighbour nn1(o);
    nn1.train({audio}, {visual});
    EXPECT_LT((nn1.predict(audio) - visual).cwiseAbs().maxCoeff(), 1e-15);  // every frame finds itself

    // k = 3 averages the visual frames of the three nearest context windows.
    o.k = 3;
    NearestNeighbour nn3(o);
    nn3.train({audio}, {visual});
    const Standardiser st({audio});
    const Eigen::MatrixXd keys = contextWindows(st.apply(audio), 3, 3);
    const Eigen::MatrixXd query = contextWindows(st.apply(audio.topRows(10)), 3, 3);
    const Eigen::MatrixXd out = nn3.predict(audio.topRows(10));
    for (int t = 0; t < 10; ++t) {
        std::vector<std::pair<double, int>> dist;
        for (int i = 0; i < 40; ++i) dist.push_back({(keys.row(i) - query.row(t)).squaredNorm(), i});
        std::sort(dist.begin(), dist.end());
        const Eigen::RowVectorXd expected = (visual.row(dist[0].second) + visual.row(dist[1].second) +
                                             visual.row(dist[2].second)) / 3;
        EXPECT_LT((out.row(t) - expected).cwiseAbs().maxCoeff(), 1e-12);
    }
}

TEST(EvalBaselines, ValidationChoosesOnHeldOutSequencesOnly) {
    const ValidationSplit s = splitForValidation(10, 0.2, 9);
    EXPECT_EQ(s.validation.size(), 2u);
    EXPECT_EQ(s.fit.size(), 8u);
    for (size_t v : s.validation) EXPECT_EQ(std::count(s.fit.begin(), s.fit.end(), v), 0);
    EXPECT_EQ(splitForValidation(10, 0.2, 9).validation, s.validation);
    EXPECT_THROW(splitForValidation(1, 0.2, 9), std::invalid_argument);

    // A huge penalty shrinks the fit to the mean; validation must reject it.
    const LinearData d(6, 0.1, 5);
    auto ridge = makeValidatedRidge({1e3, 1e-4});
    ridge->train(d.audio, d.visual);
    EXPECT_EQ(ridge->chosenLabel(), "lambda=0.0001");
    EXPECT_GT(ridge->validation().errors[0], 5 * ridge->validation().errors[1]);
    auto knn = makeValidatedNearestNeighbour({1, 5});
    knn->train(d.audio, d.visual);
    EXPECT_EQ(knn->validation().errors.size(), 2u);
    EXPECT_THROW(makeValidatedRidge({})->train(d.audio, d.visual), std::invalid_argument);
}

TEST(EvalBaselines, RejectBadInput) {
    RidgeRegression ridge;
    EXPECT_THROW(ridge.predict(Eigen::MatrixXd::Zero(3, 4)), std::logic_error);
    EXPECT_THROW(ridge.train({}, {}), std::invalid_argument);
    Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(5, 4);
    nan(2, 2) = NAN;
    EXPECT_THROW(ridge.train({nan}, {Eigen::MatrixXd::Zero(5, 2)}), std::invalid_argument);
    NearestNeighbour::Options o;
    o.k = 0;
    EXPECT_THROW(NearestNeighbour{o}, std::invalid_argument);
}

TEST(EvalFeatures, ContextWindowsClampAtTheEnds) {
    std::mt19937_64 rng(9);
    const Eigen::MatrixXd U = gaussianMatrix(7, 5, rng);
    const Eigen::MatrixXd W = mp::eval::contextWindows(U, 1, 2);
    ASSERT_EQ(W.cols(), 20);
    EXPECT_EQ(W.row(0).segment(0, 5), U.row(0));   // clamped past
    EXPECT_EQ(W.row(0).segment(5, 5), U.row(0));   // the frame itself
    EXPECT_EQ(W.row(6).segment(15, 5), U.row(6));  // clamped future
    EXPECT_EQ(W.row(3).segment(10, 5), U.row(4));
}

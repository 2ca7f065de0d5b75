// The shared GP-LVM: gradients of the training objective (free or given
// latent points, dynamics, every approximation) and of the test-time objective, learning on synthetic
// two-view data with a known 2-D latent, fitting to given latent points,
// reproducibility, and the inference model's save/load.
#include <gtest/gtest.h>

#include <cmath>

#include "common/random.hpp"
#include "gp/sgplvm.hpp"
#include "gp/sgplvm_inference.hpp"
#include "gp_fd_check.hpp"
#include "gp_test_data.hpp"
#include "io/container.hpp"

using namespace mp::gp;
using mp::test::fdMaxError;
using mp::test::makeSynthetic;
using mp::test::Synthetic;

namespace {

SgplvmConfig smallConfig() {
    SgplvmConfig c;
    c.latentDim = 2;
    c.numInducing = 5;
    c.dynamicsInducing = 4;
    c.maxIterations = 0;  // initialisation only
    return c;
}

double rms(const Mat& a, const Mat& b) { return std::sqrt((a - b).squaredNorm() / a.size()); }

}  // namespace

struct ObjectiveCase {
    const char* name;
    Approx approx;
    bool learnLatent, sharedInducing, learnDynamicsNoise;
};

class SgplvmGradient : public ::testing::TestWithParam<ObjectiveCase> {};

TEST_P(SgplvmGradient, TrainingObjectiveMatchesFiniteDifferences) {
    const ObjectiveCase oc = GetParam();
    const Synthetic data = makeSynthetic(3, 8, 1);
    SgplvmConfig cfg = smallConfig();
    cfg.approx = oc.approx;
    cfg.learnLatent = oc.learnLatent;
    cfg.sharedInducing = oc.sharedInducing;
    cfg.learnDynamicsNoise = oc.learnDynamicsNoise;
    cfg.dynamicsWeight = 0.7;
    Mat X0;  // a latent held fixed is given: here the free model's initialisation
    if (!oc.learnLatent) {
        SgplvmConfig free = cfg;
        free.learnLatent = true;
        X0 = trainSgplvm(data.audio, data.visual, free).X;
    }
    const SgplvmModel m = trainSgplvm(data.audio, data.visual, cfg, X0);
    const SgplvmObjective obj(m.data, cfg, m.params);
    const Vec theta = obj.pack(m.params);
    Vec g(theta.size());
    const double f = obj(theta, g);
    EXPECT_TRUE(std::isfinite(f));
    const SgplvmObjective::Terms t = obj.terms(theta);
    EXPECT_NEAR(f, -(t.audio + t.visual + 0.7 * t.dynamics), 1e-9 * std::abs(f));
    Vec scratch(theta.size());
    EXPECT_LT(fdMaxError([&](const Vec& th) { return obj(th, scratch); }, theta, g), 1e-5);
}

INSTANTIATE_TEST_SUITE_P(
    Variants, SgplvmGradient,
    ::testing::Values(ObjectiveCase{"fitc_free_latent", Approx::Fitc, true, false, false},
                      ObjectiveCase{"dtc_shared_inducing_learnt_dyn_noise", Approx::Dtc, true, true, true},
                      ObjectiveCase{"exact_fixed_latent", Approx::Exact, false, false, false},
                      ObjectiveCase{"fitc_fixed_latent_shared", Approx::Fitc, false, true, false}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(SgplvmInferenceGradient, TestTimeObjectiveMatchesFiniteDifferences) {
    const Synthetic data = makeSynthetic(3, 8, 2);
    for (Approx a : {Approx::Exact, Approx::Fitc}) {
        SgplvmConfig cfg = smallConfig();
        cfg.approx = a;
        const SgplvmModel m = trainSgplvm(data.audio, data.visual, cfg);
        const SgplvmInference inf = SgplvmInference::fromModel(m, 10);
        const Mat Ystar = data.audio[1].topRows(5).cast<double>();
        const Mat X0 = m.X.middleRows(8, 5).array() + 0.1;
        const Eigen::RowVectorXd prev = m.X.row(3);
        for (const Eigen::RowVectorXd* p : {static_cast<const Eigen::RowVectorXd*>(nullptr), &prev}) {
            Mat G;
            inf.testLogDensity(X0, Ystar, p, &G);
            EXPECT_LT(fdMaxError([&](const Vec& v) {
                          return inf.testLogDensity(Eigen::Map<const Mat>(v.data(), 5, 2), Ystar, p, nullptr);
                      },
                                 Eigen::Map<const Vec>(X0.data(), X0.size()), Eigen::Map<const Vec>(G.data(), G.size())),
                      1e-6)
                << approxName(a) << (p ? " with prev" : "");
        }
    }
}

namespace {

// The synthetic data's own latent trajectory, sequence by sequence, padded
// with zeros to q dimensions: given latent points of known meaning.
Mat trueLatent(int numSeqs, int length, uint64_t seed, int q) {
    mp::Rng rng(seed);
    Mat X = Mat::Zero(numSeqs * length, q);
    for (int n = 0; n < numSeqs; ++n) {
        const double phase = 6.283 * rng.uniform(), speed = 0.08 + 0.08 * rng.uniform();
        for (int t = 0; t < length; ++t) {
            const double th = phase + speed * t;
            X(n * length + t, 0) = std::cos(th);
            X(n * length + t, 1) = std::sin(2.0 * th);
            for (int k = 0; k < 6 + 4; ++k) rng.normal();  // the noise draws of makeSynthetic
        }
    }
    return X;
}

double meanRms(const Synthetic& train, const Synthetic& test) {
    Eigen::RowVectorXd mean = Eigen::RowVectorXd::Zero(4);
    int n = 0;
    for (const auto& z : train.visual) mean += z.cast<double>().colwise().sum(), n += static_cast<int>(z.rows());
    mean /= n;
    double err = 0;
    for (const auto& z : test.visual) err += rms(z.cast<double>().rowwise() - mean, Mat::Zero(z.rows(), 4));
    return err / double(test.visual.size());
}

}  // namespace

TEST(Sgplvm, LearnsASharedLatentThatPredictsVisualFromAudio) {
    const Synthetic train = makeSynthetic(8, 50, 3), test = makeSynthetic(3, 50, 4);
    SgplvmConfig cfg;
    cfg.latentDim = 4;
    cfg.approx = Approx::Fitc;
    cfg.numInducing = 40;
    cfg.dynamicsInducing = 30;
    cfg.maxIterations = 150;
    int iterations = 0;
    double firstObjective = 0.0, lastObjective = 0.0;
    const SgplvmModel m = trainSgplvm(train.audio, train.visual, cfg, {}, nullptr, [&](const IterationInfo& it) {
        if (iterations++ == 0) firstObjective = it.objective;
        lastObjective = it.objective;
        EXPECT_GE(it.elapsedSeconds, 0.0);
    });
    EXPECT_GT(iterations, 20);
    EXPECT_LT(lastObjective, firstObjective);
    const SgplvmInference inf = SgplvmInference::fromModel(m, 150);

    // SGPLVM B: Viterbi over the training latent points, refined under eq. 9.
    double errB = 0, gain = 0;
    for (size_t s = 0; s < test.audio.size(); ++s) {
        const Mat Y = test.audio[s].cast<double>(), Zt = test.visual[s].cast<double>();
        Mat XB = inf.viterbiInit(Y), ZB(Y.rows(), 4);
        LatentRefiner refiner(inf, static_cast<int>(Y.rows()));
        const double before = inf.testLogDensity(XB, Y, nullptr, nullptr);
        const double after = refiner.refine(Y, XB, 20);
        EXPECT_GE(after, before);
        EXPECT_NEAR(after, inf.testLogDensity(XB, Y, nullptr, nullptr), 1e-9 * std::abs(after));
        gain += after - before;
        for (Eigen::Index t = 0; t < Y.rows(); ++t) inf.predictVisual(XB.row(t), ZB.row(t));
        errB += rms(ZB, Zt);
    }
    EXPECT_GT(gain, 0.0);
    const double errMean = meanRms(train, test);
    RecordProperty("rms_sgplvm_b", std::to_string(errB / 3));
    RecordProperty("rms_mean", std::to_string(errMean));
    EXPECT_LT(errB / 3, 0.2 * errMean) << "B " << errB / 3 << " mean " << errMean;
}

// How a model file is trained: the latent points are an encoder's output,
// held fixed; the GPs fit them, and the visual GP decodes new latent points.
TEST(Sgplvm, FitsItsGpsToGivenLatentPoints) {
    const Synthetic train = makeSynthetic(8, 50, 3), test = makeSynthetic(3, 50, 4);
    SgplvmConfig cfg;
    cfg.latentDim = 2;
    cfg.numInducing = 40;
    cfg.dynamicsInducing = 30;
    cfg.maxIterations = 100;
    cfg.learnLatent = false;
    const Mat X0 = trueLatent(8, 50, 3, 2);
    const SgplvmModel m = trainSgplvm(train.audio, train.visual, cfg, X0);
    EXPECT_EQ((m.X - X0).cwiseAbs().maxCoeff(), 0.0);  // held fixed
    const SgplvmInference inf = SgplvmInference::fromModel(m, 100);
    const Mat Xtest = trueLatent(3, 50, 4, 2);
    double err = 0;
    for (size_t s = 0; s < test.visual.size(); ++s) {
        Mat Z(50, 4);
        for (Eigen::Index t = 0; t < 50; ++t) inf.predictVisual(Xtest.row(Eigen::Index(s) * 50 + t), Z.row(t));
        err += rms(Z, test.visual[s].cast<double>());
    }
    const double errMean = meanRms(train, test);
    EXPECT_LT(err / 3, 0.15 * errMean) << "given latent " << err / 3 << " mean " << errMean;
    Mat wrongRows = X0.topRows(10);
    EXPECT_THROW(trainSgplvm(train.audio, train.visual, cfg, wrongRows), std::invalid_argument);
}

TEST(Sgplvm, TrainingIsReproducibleWithASeed) {
    const Synthetic data = makeSynthetic(4, 20, 5);
    SgplvmConfig cfg = smallConfig();
    cfg.maxIterations = 15;
    auto serialised = [&](const SgplvmConfig& c) {
        const SgplvmModel m = trainSgplvm(data.audio, data.visual, c);
        mp::io::Container out("test");
        SgplvmInference::fromModel(m, 20).save(out);
        return std::make_pair(m.X, out.serialize());
    };
    const auto a = serialised(cfg), b = serialised(cfg);
    EXPECT_EQ((a.first - b.first).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(a.second, b.second);
    SgplvmConfig other = cfg;
    other.seed = 2;
    EXPECT_GT((serialised(other).first - a.first).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Sgplvm, InferenceModelSurvivesSaveAndLoad) {
    const Synthetic data = makeSynthetic(4, 20, 6);
    SgplvmConfig cfg = smallConfig();
    cfg.maxIterations = 10;
    const SgplvmModel m = trainSgplvm(data.audio, data.visual, cfg);
    const SgplvmInference inf = SgplvmInference::fromModel(m, 15);
    mp::io::Container c("model");
    inf.save(c, "gp/");
    const std::vector<uint8_t> bytes = c.serialize();
    const SgplvmInference back = SgplvmInference::load(mp::io::Container::parse(bytes.data(), bytes.size()), "gp/");
    EXPECT_EQ(back.latentDim(), 2);
    EXPECT_TRUE(back.hasDynamics());
    const Mat Y = data.audio[0].cast<double>();
    const Eigen::RowVectorXd x1 = m.X.row(4);
    Eigen::RowVectorXd z1(4), z2(4);
    const double v1 = inf.predictVisual(x1, z1, true), v2 = back.predictVisual(x1, z2, true);
    EXPECT_LT((z1 - z2).cwiseAbs().maxCoeff(), 1e-3);
    EXPECT_NEAR(v1, v2, 1e-3 * v1);
    const Mat X = inf.viterbiInit(Y);
    EXPECT_NEAR(inf.testLogDensity(X, Y, nullptr, nullptr), back.testLogDensity(X, Y, nullptr, nullptr),
                1e-3 * std::abs(inf.testLogDensity(X, Y, nullptr, nullptr)));
    mp::io::Container empty("model");
    EXPECT_THROW(SgplvmInference::load(empty, "gp/"), mp::io::FormatError);
}

TEST(Sgplvm, BadTrainingInputIsRejected) {
    const Synthetic data = makeSynthetic(2, 10, 7);
    SgplvmConfig cfg = smallConfig();
    std::vector<Eigen::MatrixXf> shortVisual = data.visual;
    shortVisual[1] = data.visual[1].topRows(9);  // not from itself: Eigen frees the storage first
    EXPECT_THROW(trainSgplvm(data.audio, shortVisual, cfg), std::invalid_argument);
    EXPECT_THROW(trainSgplvm(data.audio, {data.visual[0]}, cfg), std::invalid_argument);
    std::vector<Eigen::MatrixXf> nan = data.audio;
    nan[0](2, 1) = std::nanf("");
    EXPECT_THROW(trainSgplvm(nan, data.visual, cfg), std::invalid_argument);
    cfg.latentDim = 0;
    EXPECT_THROW(trainSgplvm(data.audio, data.visual, cfg), std::invalid_argument);
}

// The per-frame synthesis calls of the SGPLVM inference model make no heap
// allocation once the model is loaded: visual/audio prediction, the test-time objective with its gradient and latent
// refinement (allocations counted by malloc_counter.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "common/random.hpp"
#include "gp/sgplvm.hpp"
#include "gp/sgplvm_inference.hpp"
#include "malloc_counter.hpp"

using namespace mp::gp;

TEST(GpHotPath, PerFrameInferenceDoesNotAllocate) {
    if (!mp::test::kCanCountMallocs) GTEST_SKIP() << "malloc counting needs glibc";
    mp::Rng rng(3);
    std::vector<Eigen::MatrixXf> audio, visual;
    for (int s = 0; s < 4; ++s) {
        Eigen::MatrixXf y(25, 5), z(25, 3);
        for (int t = 0; t < 25; ++t) {
            const double th = 0.2 * t + s;
            for (int k = 0; k < 5; ++k) y(t, k) = static_cast<float>(std::sin((k + 1) * th) + 0.05 * rng.normal());
            for (int k = 0; k < 3; ++k) z(t, k) = static_cast<float>(std::cos((k + 1) * th));
        }
        audio.push_back(y);
        visual.push_back(z);
    }
    SgplvmConfig cfg;
    cfg.latentDim = 3;
    cfg.numInducing = 20;
    cfg.dynamicsInducing = 15;
    cfg.maxIterations = 10;
    const SgplvmInference inf = SgplvmInference::fromModel(trainSgplvm(audio, visual, cfg), 30);

    const int T = 6;
    const Mat Y = audio[1].topRows(T).cast<double>();
    Mat X = Mat::Constant(T, 3, 0.1), G(T, 3), Z(T, 3);
    Eigen::RowVectorXd yhat(5);
    const Eigen::RowVectorXd prev = Eigen::RowVectorXd::Zero(3);
    LatentRefiner refiner(inf, T);
    double sink = 0.0;
    const auto perFrame = [&] {
        for (int t = 0; t < T; ++t) {
            sink += inf.predictVisual(X.row(t), Z.row(t));
            sink += inf.predictAudio(X.row(t), yhat, true);
        }
        sink += inf.testLogDensity(X, Y, &prev, &G);
        sink += refiner.refine(Y, X, 3, &prev);
    };
    perFrame();  // warm-up
    ASSERT_GT(mp::test::mallocsDuring([] { Mat m(64, 64); m.setZero(); }), 0);  // the counter works
    EXPECT_EQ(mp::test::mallocsDuring(perFrame), 0);
    EXPECT_TRUE(std::isfinite(sink));
}

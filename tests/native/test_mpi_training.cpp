// Data-parallel SGPLVM training through MPI, run by ctest under
// `mpirun -np 1` and `mpirun -np 2`: rank 0 fits through train::fitOnRanks
// while the other ranks serve (what `mpirun -np K mouthpiece train` does), and
// the model must be the one-process model (bit for bit on one rank); the
// reduction gives every rank the same bits.
#include <gtest/gtest.h>

#include <cstring>

#include "common/random.hpp"
#include "distributed/mpi_world.hpp"
#include "gp_test_data.hpp"
#include "train/ranked_sgplvm.hpp"

using namespace mp;

namespace {

const distributed::MpiWorld* world = nullptr;

}  // namespace

TEST(MpiTraining, RankZeroGetsTheOneProcessModel) {
    const test::Synthetic data = test::makeSynthetic(8, 20, 4);
    gp::SgplvmConfig cfg;
    cfg.latentDim = 2;
    cfg.numInducing = 10;
    cfg.dynamicsInducing = 6;
    cfg.maxIterations = 15;
    cfg.learnLatent = false;
    Rng rng(9);
    gp::Mat X0(8 * 20, 2);
    for (int i = 0; i < X0.size(); ++i) X0.data()[i] = rng.normal();
    if (world->rank() != 0) {
        train::serveSgplvmRank(*world);
        return;
    }
    const gp::SgplvmModel ranked = train::fitOnRanks(*world)(data.audio, data.visual, cfg, X0, {});
    const gp::SgplvmModel plain = gp::trainSgplvm(data.audio, data.visual, cfg, X0);
    ASSERT_GT(plain.optimisation.iterations, 5);
    if (world->size() == 1) {
        EXPECT_EQ(ranked.optimisation.objective, plain.optimisation.objective);
        EXPECT_EQ(ranked.optimisation.x, plain.optimisation.x);
    } else {
        EXPECT_NEAR(ranked.optimisation.objective, plain.optimisation.objective,
                    1e-8 * std::abs(plain.optimisation.objective));
        EXPECT_LT((ranked.optimisation.x - plain.optimisation.x).norm() / plain.optimisation.x.norm(), 1e-6);
    }
}

TEST(MpiTraining, EveryRankGetsTheSameSum) {
    std::vector<double> v(1000);
    for (size_t i = 0; i < v.size(); ++i) v[i] = 1.0 / double(i + 1 + 7 * world->rank());
    world->dataParallel().sum(v.data(), v.size());
    double expected0 = 0;
    for (int r = 0; r < world->size(); ++r) expected0 += 1.0 / double(1 + 7 * r);
    EXPECT_NEAR(v[0], expected0, 1e-15);
    std::vector<char> bytes(v.size() * sizeof(double));
    std::memcpy(bytes.data(), v.data(), bytes.size());
    world->broadcast(bytes);  // rank 0's bits
    EXPECT_EQ(std::memcmp(bytes.data(), v.data(), bytes.size()), 0) << "rank " << world->rank();
}

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    const distributed::MpiWorld mpi;
    world = &mpi;
    return RUN_ALL_TESTS();
}

// Data-parallel evaluation of the sparse GP objectives (gp/data_parallel.hpp),
// with ranks simulated by threads that sum through a barrier: on shards of the
// frames the value and gradients are those of one process holding them all,
// training on two or three ranks gives the one-process model, and one rank
// gives it bit for bit. (MPI's own reduction is exercised by the CLI test
// under mpirun.)
#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <thread>

#include "common/random.hpp"
#include "gp/gp_likelihood.hpp"
#include "gp/sgplvm.hpp"
#include "gp_test_data.hpp"

using namespace mp::gp;

namespace {

// K threads, each a rank; sum() adds the ranks' buffers once all have arrived.
class ThreadRanks {
public:
    explicit ThreadRanks(int ranks) : ranks_(ranks) {}

    DataParallel rank(int r) {
        return {r, ranks_, [this](double* v, size_t n) { add(v, n); }};
    }

    template <class F>
    void run(F f) {
        std::vector<std::thread> threads;
        for (int r = 0; r < ranks_; ++r) threads.emplace_back([&f, this, r] { f(rank(r)); });
        for (auto& t : threads) t.join();
    }

private:
    void add(double* v, size_t n) {
        std::unique_lock<std::mutex> lock(mutex_);
        const long round = round_;
        if (arrived_ == 0) sum_.assign(n, 0.0);
        for (size_t i = 0; i < n; ++i) sum_[i] += v[i];
        if (++arrived_ == ranks_) {
            result_ = sum_;
            arrived_ = 0;
            ++round_;
            done_.notify_all();
        } else {
            done_.wait(lock, [&] { return round_ != round; });
        }
        std::copy(result_.begin(), result_.end(), v);
    }

    int ranks_;
    std::mutex mutex_;
    std::condition_variable done_;
    int arrived_ = 0;
    long round_ = 0;
    std::vector<double> sum_, result_;
};

Mat randomMat(mp::Rng& rng, int rows, int cols) {
    Mat m(rows, cols);
    for (int i = 0; i < m.size(); ++i) m.data()[i] = rng.normal();
    return m;
}

double relDiff(const Mat& a, const Mat& b) { return (a - b).norm() / std::max(b.norm(), 1e-300); }

}  // namespace

class ShardedLikelihood : public ::testing::TestWithParam<Approx> {};

TEST_P(ShardedLikelihood, IsTheLikelihoodOfAllTheFrames) {
    mp::Rng rng(3);
    const int N = 60;
    const Mat X = randomMat(rng, N, 2), Y = randomMat(rng, N, 3), Xu = randomMat(rng, 7, 2);
    Kernel k;
    k.addRbf(2, true, 1.3, 0.7).addBias(0.2);
    GpGradient whole;
    const double L = gpLogLikelihood(k, 1.5, X, Y, GetParam(), Xu, &whole, true);

    const std::vector<int> starts = {0, 20, 45, N};
    std::vector<double> values(3);
    std::vector<GpGradient> parts(3);
    ThreadRanks ranks(3);
    ranks.run([&](const DataParallel& p) {
        const int a = starts[size_t(p.rank)], n = starts[size_t(p.rank) + 1] - a;
        values[size_t(p.rank)] = gpLogLikelihood(k, 1.5, X.middleRows(a, n), Y.middleRows(a, n), GetParam(), Xu,
                                                 &parts[size_t(p.rank)], true, &p.sum);
    });
    for (int r = 0; r < 3; ++r) {
        const auto& g = parts[size_t(r)];
        const int a = starts[size_t(r)], n = starts[size_t(r) + 1] - a;
        EXPECT_NEAR(values[size_t(r)], L, 1e-10 * std::abs(L));
        EXPECT_LT(relDiff(g.dKernel, whole.dKernel), 1e-10);
        EXPECT_LT(relDiff(g.dXu, whole.dXu), 1e-10);
        EXPECT_NEAR(g.dLogBeta, whole.dLogBeta, 1e-10 * std::abs(whole.dLogBeta));
        EXPECT_LT(relDiff(g.dX, whole.dX.middleRows(a, n)), 1e-10);  // this shard's rows
        EXPECT_LT(relDiff(g.dY, whole.dY.middleRows(a, n)), 1e-10);
    }
    // Without the gradient, the value alone.
    ranks.run([&](const DataParallel& p) {
        const int a = starts[size_t(p.rank)], n = starts[size_t(p.rank) + 1] - a;
        values[size_t(p.rank)] =
            gpLogLikelihood(k, 1.5, X.middleRows(a, n), Y.middleRows(a, n), GetParam(), Xu, nullptr, false, &p.sum);
    });
    for (double v : values) EXPECT_NEAR(v, L, 1e-10 * std::abs(L));
}

INSTANTIATE_TEST_SUITE_P(Sparse, ShardedLikelihood, ::testing::Values(Approx::Fitc, Approx::Dtc),
                         [](const auto& info) { return std::string(approxName(info.param)); });

namespace {

struct Problem {
    mp::test::Synthetic data;
    SgplvmConfig cfg;
    Mat X0;
};

// Given latent points (the trained path), FITC, dynamics on.
Problem fixedLatentProblem() {
    Problem p{mp::test::makeSynthetic(7, 15, 2), {}, {}};
    p.cfg.latentDim = 2;
    p.cfg.numInducing = 8;
    p.cfg.dynamicsInducing = 6;
    p.cfg.maxIterations = 12;
    p.cfg.learnLatent = false;
    mp::Rng rng(5);
    p.X0 = randomMat(rng, 7 * 15, 2);
    return p;
}

}  // namespace

TEST(DataParallelTraining, OneRankIsThePlainModelBitForBit) {
    const Problem pb = fixedLatentProblem();
    const SgplvmModel plain = trainSgplvm(pb.data.audio, pb.data.visual, pb.cfg, pb.X0);
    ThreadRanks one(1);
    const SgplvmModel ranked = trainSgplvm(pb.data.audio, pb.data.visual, pb.cfg, pb.X0, nullptr, {}, {}, one.rank(0));
    EXPECT_GT(plain.optimisation.iterations, 5);
    EXPECT_EQ(ranked.optimisation.objective, plain.optimisation.objective);
    EXPECT_EQ(ranked.optimisation.x, plain.optimisation.x);
}

TEST(DataParallelTraining, TwoAndThreeRanksTrainTheOneProcessModel) {
    const Problem pb = fixedLatentProblem();
    const SgplvmModel plain = trainSgplvm(pb.data.audio, pb.data.visual, pb.cfg, pb.X0);
    for (int K : {2, 3}) {
        std::vector<SgplvmModel> models(static_cast<size_t>(K));
        ThreadRanks ranks(K);
        ranks.run([&](const DataParallel& p) {
            models[size_t(p.rank)] = trainSgplvm(pb.data.audio, pb.data.visual, pb.cfg, pb.X0, nullptr, {}, {}, p);
        });
        for (const auto& m : models) {
            EXPECT_EQ(m.optimisation.x, models[0].optimisation.x) << "ranks disagree";  // lockstep
            EXPECT_NEAR(m.optimisation.objective, plain.optimisation.objective,
                        1e-8 * std::abs(plain.optimisation.objective)) << K << " ranks";
            EXPECT_LT((m.optimisation.x - plain.optimisation.x).norm() / plain.optimisation.x.norm(), 1e-6);
        }
    }
}

TEST(DataParallelTraining, WhatCannotBeShardedIsRefusedBeforeAnyRankWaits) {
    Problem pb = fixedLatentProblem();
    ThreadRanks many(8);  // 7 sequences
    EXPECT_THROW(trainSgplvm(pb.data.audio, pb.data.visual, pb.cfg, pb.X0, nullptr, {}, {}, many.rank(0)),
                 std::invalid_argument);
    ThreadRanks two(2);
    pb.cfg.learnLatent = true;  // X would be split across ranks
    EXPECT_THROW(trainSgplvm(pb.data.audio, pb.data.visual, pb.cfg, pb.X0, nullptr, {}, {}, two.rank(0)),
                 std::invalid_argument);
    pb.cfg.learnLatent = false;
    pb.cfg.approx = Approx::Exact;
    EXPECT_THROW(trainSgplvm(pb.data.audio, pb.data.visual, pb.cfg, pb.X0, nullptr, {}, {}, two.rank(0)),
                 std::invalid_argument);
}

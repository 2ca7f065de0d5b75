// Training nn networks with libtorch (src/learn): the torch module computes
// what the portable nn forward computes (imported and exported weights, with
// future context), the external-gradient path is the true gradient, small
// regression tasks are learnt (a causal filter, a look-ahead, a nonlinear
// target, masked and cropped data), and seeded runs repeat exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "learn/encoder.hpp"
#include "learn/regressors.hpp"
#include "learn/trainer.hpp"
#include "nn_test_util.hpp"

using mp::learn::Encoder;
using mp::learn::Sample;
using mp::learn::TrainOptions;
using mp::nn::Frames;
using mp::nn::Layer;
using mp::nn::Network;
using mp::nn::Spec;
using mp::test::randomise;

namespace {

Frames noise(Eigen::Index T, Eigen::Index D, uint64_t seed, float sigma = 1) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> n(0, sigma);
    Frames x(T, D);
    for (Eigen::Index k = 0; k < x.size(); ++k) x.data()[k] = n(rng);
    return x;
}

float maxDiff(const Frames& a, const Frames& b) { return (a - b).cwiseAbs().maxCoeff(); }

// y_n = sum_j h_j x_{n-j} over one channel.
Frames causalFilter(const Frames& x, const std::vector<float>& h) {
    Frames y = Frames::Zero(x.rows(), 1);
    for (Eigen::Index n = 0; n < x.rows(); ++n)
        for (size_t j = 0; j < h.size(); ++j)
            if (n >= Eigen::Index(j)) y(n, 0) += h[j] * x(n - Eigen::Index(j), 0);
    return y;
}

Spec single(int inputs, Layer layer, int future = 0) {
    Spec s;
    s.inputs = inputs;
    s.future = future;
    s.layers = {std::move(layer)};
    return s;
}

std::shared_ptr<std::vector<Sample>> filterData(int sequences, Eigen::Index T, const std::vector<float>& h,
                                                uint64_t seed) {
    auto data = std::make_shared<std::vector<Sample>>();
    for (int i = 0; i < sequences; ++i) {
        Sample s;
        s.inputs = noise(T, 1, seed + uint64_t(i));
        s.targets = causalFilter(s.inputs, h);
        data->push_back(std::move(s));
    }
    return data;
}

TrainOptions quick(int epochs, double lr) {
    TrainOptions o;
    o.epochs = epochs;
    o.batchSize = 4;
    o.learningRate = lr;
    return o;
}

}  // namespace

TEST(LearnTorch, ForwardEqualsNnForwardForImportedWeights) {
    Spec nested;
    nested.inputs = 4;
    nested.future = 1;
    nested.layers = {Layer::conv(4, 6, 2, 1), Layer::tanh(),
                     Layer::residual({Layer::conv(6, 6, 3, 2), Layer::relu(),
                                      Layer::residual({Layer::conv(6, 6, 2, 3), Layer::tanh()})}),
                     Layer::conv(6, 3)};
    for (const Spec& spec : {mp::nn::tcnSpec(4, 16, 5, 3, 3, 0), mp::nn::tcnSpec(4, 16, 5, 3, 3, 4),
                             mp::nn::mlpSpec(4, 3, 2, {32, 32}, 3), nested}) {
        Network net(spec);
        randomise(net, 21);
        Encoder enc(net);
        EXPECT_EQ(enc.spec(), spec);
        // Sequences of different lengths share one padded batch.
        const std::vector<Frames> inputs = {noise(50, 4, 1), noise(1, 4, 2), noise(77, 4, 3)};
        const std::vector<Frames> torchOut = enc.forward(inputs);
        ASSERT_EQ(torchOut.size(), inputs.size());
        for (size_t i = 0; i < inputs.size(); ++i) {
            const Frames nnOut = net.forward(inputs[i]);
            ASSERT_EQ(torchOut[i].rows(), nnOut.rows());
            EXPECT_LE(maxDiff(torchOut[i], nnOut), 1e-5f) << "sequence " << i << " future " << spec.future;
        }
    }
}

TEST(LearnTorch, ExportedWeightsGiveTheTorchForward) {
    for (const Spec& spec : {mp::nn::tcnSpec(5, 24, 4, 2, 3, 2), mp::nn::mlpSpec(5, 4, 1, {16}, 2)}) {
        Encoder enc(spec, {0, 0, 3, 1});  // PyTorch's own initialisation
        const Frames x = noise(60, 5, 4);
        const Frames torchOut = enc.forward({x})[0];
        EXPECT_LE(maxDiff(enc.network().forward(x), torchOut), 1e-5f);
        EXPECT_GT(torchOut.cwiseAbs().maxCoeff(), 1e-3f);  // not trivially zero
    }
}

TEST(LearnTorch, BackwardOfAGivenOutputGradientIsTheTrueGradient) {
    // L(w) = sum <G, prediction(w)>; its directional derivative by central
    // differences (tanh keeps it smooth) against gradient() . v.
    Spec spec;
    spec.inputs = 3;
    spec.future = 1;
    spec.layers = {Layer::conv(3, 5, 3, 2), Layer::tanh(), Layer::residual({Layer::conv(5, 5, 2, 1), Layer::tanh()}),
                   Layer::conv(5, 2)};
    Encoder enc(spec);
    const std::vector<Frames> x = {noise(20, 3, 7), noise(13, 3, 8)};
    const std::vector<Frames> g = {noise(20, 2, 9), noise(13, 2, 10)};
    auto loss = [&] {
        const auto y = enc.forward(x);
        double l = 0;
        for (size_t i = 0; i < y.size(); ++i) l += double((y[i].array() * g[i].array()).sum());
        return l;
    };
    enc.zeroGradient();
    enc.forward(x);
    enc.backward(g);
    const Eigen::VectorXd grad = enc.gradient(), w0 = enc.parameters();
    ASSERT_EQ(grad.size(), spec.parameterCount());
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0, 1);
    for (int trial = 0; trial < 3; ++trial) {
        Eigen::VectorXd v(w0.size());
        for (Eigen::Index k = 0; k < v.size(); ++k) v[k] = n(rng);
        v.normalize();
        const double eps = 1e-2;
        enc.setParameters(w0 + eps * v);
        const double up = loss();
        enc.setParameters(w0 - eps * v);
        const double down = loss();
        const double fd = (up - down) / (2 * eps), an = grad.dot(v);
        EXPECT_NEAR(fd, an, 2e-3 * std::max(1.0, std::abs(an))) << "trial " << trial;
    }
    enc.setParameters(w0);
    EXPECT_EQ(enc.parameters(), w0);
}

TEST(LearnTorch, StepsOnAnExternalGradientFitATarget) {
    // Joint training's loop: predictions out, dL/dPredictions from elsewhere, back, step.
    const std::vector<float> h = {0.5f, -1.f, 0.25f};
    const Frames x = noise(200, 1, 11), target = causalFilter(x, h);
    Encoder enc(single(1, Layer::conv(1, 1, 3)), {0, 0, 2, 1});
    double first = 0, last = 0;
    for (int it = 0; it < 300; ++it) {
        const Frames y = enc.forward({x})[0];
        const Frames d = 2 * (y - target) / float(y.rows());
        const double mse = double((y - target).squaredNorm()) / double(y.rows());
        (it == 0 ? first : last) = mse;
        enc.backward({d});
        enc.step(0.02);
    }
    EXPECT_LT(last, 1e-3 * first);
}

TEST(LearnTrain, LearnsACausalFilterExactly) {
    const std::vector<float> h = {0.8f, -0.5f, 0.3f, 0.1f};
    auto data = filterData(16, 120, h, 100);
    Encoder enc(single(1, Layer::conv(1, 1, 4)));
    const auto r = mp::learn::train(enc, data->size(), mp::learn::fixedSamples(data), quick(60, 0.05));
    // Tap j of the kernel (oldest first) weighs x_{n-3+j}: h reversed.
    const auto& w = r.network.conv(0).weights;
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(w(0, 3 - j), h[size_t(j)], 0.01) << "tap " << j;
    EXPECT_NEAR(r.network.conv(0).bias[0], 0, 0.01);
    EXPECT_LT(r.history.back().trainLoss, 1e-4);
    EXPECT_EQ(int(r.history.size()), 60);
}

TEST(LearnTrain, FutureContextIsAlignedWithTheTargets) {
    // y_n = x_{n+2}: learnable with 2 frames of future, not without.
    auto data = std::make_shared<std::vector<Sample>>();
    for (int i = 0; i < 12; ++i) {
        Sample s;
        s.inputs = noise(80, 1, 200 + uint64_t(i));
        s.targets = Frames(80, 1);
        for (Eigen::Index n = 0; n < 80; ++n) s.targets(n, 0) = s.inputs(std::min<Eigen::Index>(n + 2, 79), 0);
        data->push_back(std::move(s));
    }
    double loss[2];
    for (int future : {0, 2}) {
        Encoder enc(single(1, Layer::conv(1, 1, 3), future));
        loss[future / 2] =
            mp::learn::train(enc, data->size(), mp::learn::fixedSamples(data), quick(60, 0.05)).history.back().trainLoss;
    }
    EXPECT_GT(loss[0], 0.8);  // the target's variance is 1
    EXPECT_LT(loss[1], 1e-4);
}

TEST(LearnTrain, TcnLearnsANonlinearTargetWithCropsAndAMask) {
    // y_n = x_{n-1} x_{n-6} + |x_n|: needs 6 frames of history and a nonlinearity.
    // Crops of 24 frames out of 200; every 5th frame's target is garbage and masked out.
    auto data = std::make_shared<std::vector<Sample>>();
    double var = 0, count = 0;
    for (int i = 0; i < 24; ++i) {
        Sample s;
        s.inputs = noise(200, 2, 300 + uint64_t(i));
        s.targets = Frames::Zero(200, 1);
        s.mask.assign(200, 1);
        for (Eigen::Index n = 0; n < 200; ++n) {
            const float a = n >= 1 ? s.inputs(n - 1, 0) : 0, b = n >= 6 ? s.inputs(n - 6, 1) : 0;
            s.targets(n, 0) = a * b + std::abs(s.inputs(n, 0));
            if (n % 5 == 0) s.targets(n, 0) = n % 10 ? 1e3f : std::nanf(""), s.mask[size_t(n)] = 0;
            else var += double(s.targets(n, 0)) * s.targets(n, 0), count += 1;
        }
        data->push_back(std::move(s));
    }
    double mean = 0;
    for (const auto& s : *data)
        for (Eigen::Index n = 0; n < 200; ++n)
            if (s.mask[size_t(n)]) mean += s.targets(n, 0);
    mean /= count;
    var = var / count - mean * mean;
    Encoder enc(mp::nn::tcnSpec(2, 32, 3, 1), {0, 1e-4, 4, 1});
    TrainOptions o = quick(80, 3e-3);
    o.cropFrames = 24;
    const auto r = mp::learn::train(enc, data->size(), mp::learn::fixedSamples(data), o);
    std::printf("nonlinear target: variance %.3f, final training loss %.4f\n", var, r.history.back().trainLoss);
    EXPECT_LT(r.history.back().trainLoss, 0.1 * var);
    // And the exported network does as well on a fresh sequence, scored in full.
    Sample fresh;
    fresh.inputs = noise(200, 2, 999);
    Frames truth(200, 1);
    for (Eigen::Index n = 0; n < 200; ++n)
        truth(n, 0) = (n >= 1 ? fresh.inputs(n - 1, 0) : 0) * (n >= 6 ? fresh.inputs(n - 6, 1) : 0) +
                      std::abs(fresh.inputs(n, 0));
    const double mse = double((r.network.forward(fresh.inputs) - truth).squaredNorm()) / 200;
    EXPECT_LT(mse, 0.15 * var);
}

TEST(LearnTrain, AnOutputLossComputedOutsideTorchTrainsTheNetwork) {
    // The MSE to a causal filter's output, given only through the output-loss
    // hook (as the GP-LVM's objective would be): the samples carry no targets.
    const std::vector<float> h = {0.6f, 0.3f};
    auto data = filterData(8, 50, h, 900);
    std::vector<Frames> truth;
    for (auto& s : *data) truth.push_back(s.targets), s.targets = Frames(50, 0);
    int calls = 0;
    bool framesInRange = true;
    TrainOptions o = quick(60, 0.05);
    o.targetWeight = 0;
    o.cropFrames = 20;
    o.hooks = mp::learn::outputLossHooks([&](const mp::learn::OutputBatch& b, std::vector<Frames>& d) {
        ++calls;
        double loss = 0, n = 0;
        for (size_t i = 0; i < b.predictions.size(); ++i) {
            d[i] = Frames::Zero(b.predictions[i].rows(), 1);
            for (Eigen::Index m = 0; m < b.predictions[i].rows(); ++m) {
                if (!b.mask[i][size_t(m)]) continue;
                const long frame = m + b.firstFrame[i];
                framesInRange = framesInRange && frame >= 0 && frame < 50;
                const float e = b.predictions[i](m, 0) - truth[b.sequences[i]](std::clamp(frame, 0L, 49L), 0);
                loss += double(e) * e, d[i](m, 0) = 2 * e, n += 1;
            }
        }
        for (auto& g : d) g /= float(n);
        return loss / n;
    });
    Encoder enc(single(1, Layer::conv(1, 1, 2)));
    const auto r = mp::learn::train(enc, data->size(), mp::learn::fixedSamples(data), o);
    EXPECT_EQ(calls, 60 * 2);
    EXPECT_TRUE(framesInRange);
    EXPECT_NEAR(r.network.conv(0).weights(0, 1), h[0], 0.01);
    EXPECT_NEAR(r.network.conv(0).weights(0, 0), h[1], 0.01);
    EXPECT_LT(r.history.back().trainLoss, 1e-4);  // the hook's value is the reported loss
}

TEST(LearnTrain, SeededRunsRepeatExactly) {
    auto data = filterData(10, 60, {1.f, 0.5f}, 400);
    auto run = [&] {
        Encoder enc(mp::nn::tcnSpec(1, 8, 2, 1), {0.2, 1e-2, 9, 1});
        TrainOptions o = quick(8, 1e-2);
        o.cropFrames = 20;
        std::vector<double> losses;
        for (const auto& e : mp::learn::train(enc, data->size(), mp::learn::fixedSamples(data), o).history)
            losses.push_back(e.trainLoss);
        return losses;
    };
    const auto a = run(), b = run();
    ASSERT_EQ(a.size(), 8u);
    EXPECT_EQ(a, b);
    EXPECT_NE(a.front(), a.back());
}

TEST(LearnTrain, ASamplerIsAskedForEverySequenceEveryEpoch) {
    // Augmentation: a fresh noisy copy each epoch.
    const std::vector<float> h = {1.f, -1.f};
    auto clean = filterData(6, 50, h, 500);
    std::vector<std::vector<int>> calls(6);
    auto sampler = [&](int epoch, size_t i) {
        calls[i].push_back(epoch);
        Sample s = (*clean)[i];
        s.inputs += noise(50, 1, 1000 + uint64_t(epoch * 10) + i, 0.01f);
        return s;
    };
    Encoder enc(single(1, Layer::conv(1, 1, 2)));
    mp::learn::train(enc, 6, sampler, quick(5, 0.05));
    for (const auto& c : calls) EXPECT_EQ(c, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(LearnTrain, KeepsTheBestValidationEpochAndReportsProgress) {
    const std::vector<float> h = {0.7f, 0.2f};
    auto data = filterData(8, 60, h, 600);
    std::vector<Sample> validation = *filterData(3, 60, h, 700);
    Encoder enc(single(1, Layer::conv(1, 1, 2)));
    TrainOptions o = quick(30, 0.2);  // a high rate: the validation loss is not monotone
    std::vector<int> seen;
    const auto r = mp::learn::train(enc, data->size(), mp::learn::fixedSamples(data), o, validation,
                                    [&](const mp::learn::EpochReport& e) {
                                        seen.push_back(e.epoch);
                                        EXPECT_EQ(e.epochs, 30);
                                        EXPECT_GE(e.elapsed, 0);
                                        EXPECT_GE(e.eta, 0);
                                        EXPECT_EQ(e.frames, 8 * 60);
                                    });
    ASSERT_EQ(seen.size(), 30u);
    int best = 0;
    for (int e = 1; e < 30; ++e)
        if (r.history[size_t(e)].validationLoss < r.history[size_t(best)].validationLoss) best = e;
    EXPECT_EQ(r.bestEpoch, best);
    EXPECT_LT(best, 29);  // so the weights kept are not simply the last epoch's
    EXPECT_EQ(r.bestValidationLoss, r.history[size_t(best)].validationLoss);
    // The kept weights are that epoch's: their validation MSE is its loss.
    double se = 0, n = 0;
    for (const auto& v : validation) se += double((r.network.forward(v.inputs) - v.targets).squaredNorm()), n += 60;
    EXPECT_NEAR(se / n, r.bestValidationLoss, 1e-5 + 1e-4 * r.bestValidationLoss);
    // The encoder ends with them too.
    EXPECT_EQ(enc.network().conv(0).weights, r.network.conv(0).weights);
    // Early stopping.
    Encoder again(single(1, Layer::conv(1, 1, 2)));
    o.patience = 2;
    const auto stopped = mp::learn::train(again, data->size(), mp::learn::fixedSamples(data), o, validation);
    EXPECT_LE(int(stopped.history.size()), stopped.bestEpoch + 3);
}

TEST(LearnTrain, BadSamplesAndOptionsAreRefused) {
    auto data = filterData(2, 30, {1.f}, 800);
    (*data)[1].targets.conservativeResize(29, 1);
    Encoder enc(single(1, Layer::conv(1, 1, 2)));
    try {
        mp::learn::train(enc, 2, mp::learn::fixedSamples(data), quick(1, 0.01));
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("training sequence 1: targets have 29 rows"), std::string::npos)
            << e.what();
    }
    TrainOptions o = quick(1, 0.01);
    o.targetWeight = 0;
    EXPECT_THROW(o.validate(), std::invalid_argument);  // no hook to train by
    EXPECT_THROW(enc.forward({noise(5, 2, 1)}), std::invalid_argument);  // wrong width
}

TEST(LearnRegressors, LearnFromAudioAtFourFramesPerVideoFrame) {
    // 100 Hz "audio": 3 slow sinusoids of random frequency and phase; video
    // frame t shows g at its centre, audio time 4t + 0.75, where g is a
    // nonlinear function of the audio then and 2 frames before.
    const mp::synth::FrameRates rates{4, 1.25};
    auto make = [&](uint64_t seed, Eigen::MatrixXd& audio, Eigen::MatrixXd& visual) {
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<double> freq(0.03, 0.15), phase(0, 2 * M_PI);
        const double w[3] = {freq(rng), freq(rng), freq(rng)}, p[3] = {phase(rng), phase(rng), phase(rng)};
        auto a = [&](int k, double n) { return std::sin(w[k] * n + p[k]); };
        audio.resize(302, 3);
        for (Eigen::Index n = 0; n < 302; ++n)
            for (int k = 0; k < 3; ++k) audio(n, k) = a(k, double(n));
        visual.resize(rates.videoFrames(302), 2);
        for (Eigen::Index t = 0; t < visual.rows(); ++t) {
            const double u = 4.0 * double(t) + 0.75;
            visual(t, 0) = std::tanh(2 * a(0, u)) + a(1, u - 2);
            visual(t, 1) = 3 * a(2, u) * a(2, u);
        }
    };
    std::vector<Eigen::MatrixXd> audio(12), visual(12);
    for (size_t i = 0; i < audio.size(); ++i) make(50 + i, audio[i], visual[i]);
    auto options = mp::learn::mlpOptions(rates);
    options.training.epochs = 40;
    mp::learn::NeuralRegressor net(options);
    EXPECT_EQ(net.name(), "mlp");
    net.train(audio, visual);
    Eigen::MatrixXd a, v;
    make(999, a, v);
    const Eigen::MatrixXd p = net.predict(a);
    ASSERT_EQ(p.rows(), v.rows());
    for (Eigen::Index k = 0; k < 2; ++k) {
        const double corr = (p.col(k).array() - p.col(k).mean()).matrix().dot((v.col(k).array() - v.col(k).mean()).matrix()) /
                            std::sqrt((p.col(k).array() - p.col(k).mean()).square().sum() *
                                      (v.col(k).array() - v.col(k).mean()).square().sum());
        EXPECT_GT(corr, 0.95) << "visual column " << k;
    }
    EXPECT_LT(net.training().bestEpoch, int(net.training().history.size()));
    // Lengths that do not match the rates are refused.
    visual[3].conservativeResize(70, 2);
    mp::learn::NeuralRegressor again(options);
    EXPECT_THROW(again.train(audio, visual), std::invalid_argument);
    auto tooFar = mp::learn::tcnOptions(rates);
    tooFar.future = 9;
    EXPECT_THROW(mp::learn::NeuralRegressor{tooFar}, std::invalid_argument);
}

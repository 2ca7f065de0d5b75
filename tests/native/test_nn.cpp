// The portable encoder network (src/nn): forwards of nets small enough to
// compute by hand, the window MLP against its definition, streaming against
// offline, cost figures, save/load (f32 exact, f16 within its rounding), and
// files with a bad spec or weights refused with the field named.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <random>

#include "io/container.hpp"
#include "nn/network.hpp"
#include "nn/streaming.hpp"
#include "malloc_counter.hpp"
#include "nn_test_util.hpp"
#include "video_test_util.hpp"

using mp::nn::Frames;
using mp::nn::Layer;
using mp::nn::Network;
using mp::nn::Spec;
using mp::nn::StreamingNetwork;
using mp::test::randomise;

namespace {

Frames rows(std::initializer_list<std::initializer_list<float>> r) {
    Frames m(Eigen::Index(r.size()), Eigen::Index(r.begin()->size()));
    Eigen::Index i = 0;
    for (const auto& row : r) {
        Eigen::Index j = 0;
        for (float v : row) m(i, j++) = v;
        ++i;
    }
    return m;
}

Spec specOf(int inputs, std::vector<Layer> layers, int future = 0) {
    Spec s;
    s.inputs = inputs;
    s.future = future;
    s.layers = std::move(layers);
    return s;
}

Frames randomFrames(Eigen::Index T, Eigen::Index D, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> n(0, 1);
    Frames x(T, D);
    for (Eigen::Index k = 0; k < x.size(); ++k) x.data()[k] = n(rng);
    return x;
}

Frames streamed(StreamingNetwork& s, const Network& net, const Frames& x) {
    Frames y(x.rows(), net.outputs());
    Eigen::VectorXf out(net.outputs());
    long n = 0;
    for (Eigen::Index t = 0; t < x.rows(); ++t)
        if (s.push(x.row(t).data(), out.data())) y.row(n++) = out;
    EXPECT_EQ(n, std::max<long>(0, long(x.rows()) - net.future()));
    while (s.flush(out.data())) {
        if (n == y.rows()) {
            ADD_FAILURE() << "more outputs than inputs";
            break;
        }
        y.row(n++) = out;
    }
    EXPECT_EQ(n, y.rows());
    return y;
}

float maxRelDiff(const Frames& a, const Frames& b) {
    return (a - b).cwiseAbs().maxCoeff() / std::max(1.f, b.cwiseAbs().maxCoeff());
}

Spec testTcn(int future) { return mp::nn::tcnSpec(5, 12, 4, 3, 3, future); }

}  // namespace

TEST(NnForward, CausalDilatedConvByHand) {
    // y_n = 2 x_{n-d} + 3 x_n + 1, zeros before the first frame.
    Network d1(specOf(1, {Layer::conv(1, 1, 2, 1)}));
    d1.conv(0).weights << 2, 3;
    d1.conv(0).bias << 1;
    EXPECT_EQ(d1.forward(rows({{1}, {2}, {3}})), rows({{4}, {9}, {14}}));
    Network d2(specOf(1, {Layer::conv(1, 1, 2, 2)}));
    d2.conv(0) = d1.conv(0);
    EXPECT_EQ(d2.forward(rows({{1}, {2}, {3}, {4}})), rows({{4}, {7}, {12}, {17}}));
    // Future 1: frame n is the output at n + 1, the input's last frame repeated.
    Network f1(specOf(1, {Layer::conv(1, 1, 2, 1)}, 1));
    f1.conv(0) = d1.conv(0);
    EXPECT_EQ(f1.forward(rows({{1}, {2}, {3}})), rows({{9}, {14}, {16}}));
}

TEST(NnForward, ChannelsActivationsAndResidualByHand) {
    // 2 -> 1 channels, kernel 1: y = x0 + 10 x1 - 5; then tanh.
    Network lin(specOf(2, {Layer::conv(2, 1), Layer::tanh()}));
    lin.conv(0).weights << 1, 10;
    lin.conv(0).bias << -5;
    const Frames y = lin.forward(rows({{1, 0.5f}, {0, 0.4f}}));
    EXPECT_FLOAT_EQ(y(0, 0), std::tanh(1.f));
    EXPECT_FLOAT_EQ(y(1, 0), std::tanh(-1.f));
    // Kernel 2 over 2 channels: columns are [tap 0 (older): c0 c1 | tap 1 (newer): c0 c1].
    Network k2(specOf(2, {Layer::conv(2, 1, 2, 1)}));
    k2.conv(0).weights << 1, 2, 3, 4;
    k2.conv(0).bias << 0;
    EXPECT_EQ(k2.forward(rows({{1, 1}, {10, 100}})), rows({{7}, {433}}));
    // h + relu(-h).
    Network res(specOf(1, {Layer::residual({Layer::conv(1, 1), Layer::relu()})}));
    res.conv(0).weights << -1;
    res.conv(0).bias << 0;
    EXPECT_EQ(res.forward(rows({{1}, {-2}})), rows({{1}, {0}}));
}

TEST(NnForward, WindowMlpIsTheWindowedPerceptron) {
    const int D = 3, past = 2, future = 1, H = 6, O = 2;
    Network net(mp::nn::mlpSpec(D, past, future, {H}, O));
    randomise(net, 7);
    const Frames x = randomFrames(9, D, 8);
    const Frames y = net.forward(x);
    ASSERT_EQ(y.rows(), 9);
    for (Eigen::Index n = 0; n < x.rows(); ++n) {
        // Window n - past .. n + future: zeros before the start, the last frame repeated after the end.
        Eigen::VectorXf u(D * (past + 1 + future));
        for (int j = 0; j <= past + future; ++j) {
            const Eigen::Index t = n - past + j;
            u.segment(j * D, D) = t < 0 ? Eigen::VectorXf::Zero(D)
                                        : Eigen::VectorXf(x.row(std::min(t, x.rows() - 1)).transpose());
        }
        const Eigen::VectorXf h = (net.conv(0).weights * u + net.conv(0).bias).cwiseMax(0.f);
        const Eigen::VectorXf o = net.conv(1).weights * h + net.conv(1).bias;
        EXPECT_LE((y.row(n).transpose() - o).cwiseAbs().maxCoeff(), 1e-5f) << "frame " << n;
    }
}

TEST(NnForward, CostFigures) {
    const Network tcn(mp::nn::tcnSpec(40, 64, 5, 8));
    EXPECT_EQ(tcn.multiplyAdds(), 40 * 64 + 5 * 3 * 64 * 64 + 64 * 8);
    EXPECT_EQ(tcn.parameterCount(), tcn.multiplyAdds() + 64 + 5 * 64 + 8);
    EXPECT_EQ(tcn.spec().history(), 2 * (1 + 2 + 4 + 8 + 16));
    const Network mlp(mp::nn::mlpSpec(13, 3, 2, {256, 256}, 15));
    EXPECT_EQ(mlp.multiplyAdds(), 13 * 6 * 256 + 256 * 256 + 256 * 15);
    EXPECT_EQ(mlp.spec().history(), 5);
}

TEST(NnSpec, InconsistentSpecsAreRefusedNamingTheLayer) {
    using mp::test::errorOf;
    EXPECT_NE(errorOf([] { Network(specOf(4, {Layer::conv(4, 8), Layer::conv(7, 2)})); }).find("layer 1: in is 7"),
              std::string::npos);
    EXPECT_NE(errorOf([] { Network(specOf(4, {Layer::conv(4, 8, 0)})); }).find("layer 0: kernel is 0"),
              std::string::npos);
    EXPECT_NE(errorOf([] { Network(specOf(4, {Layer::residual({Layer::conv(4, 5)})})); }).find("keep the width"),
              std::string::npos);
    EXPECT_NE(errorOf([] { Network(specOf(4, {Layer::residual({})})); }).find("layer 0: has no layers"),
              std::string::npos);
    EXPECT_NE(errorOf([] { Network(specOf(4, {})); }).find("network: has no layers"), std::string::npos);
    EXPECT_NE(errorOf([] { Network(specOf(4, {Layer::conv(4, 9000)})); }).find("out is 9000"), std::string::npos);
    EXPECT_NE(errorOf([] { Network(specOf(4, {Layer::conv(4, 4)}, -1)); }).find("future is -1"), std::string::npos);
}

TEST(NnStreaming, EqualsOfflineForTcnAndMlpWithAndWithoutFuture) {
    float worst = 0;
    for (const Spec& spec : {testTcn(0), testTcn(3), mp::nn::mlpSpec(5, 3, 2, {16, 16}, 3),
                             mp::nn::mlpSpec(5, 0, 0, {8}, 2)}) {
        Network net(spec);
        randomise(net, 11);
        for (Eigen::Index T : {1, 2, 5, 70}) {
            const Frames x = randomFrames(T, net.inputs(), 100 + uint64_t(T));
            const Frames offline = net.forward(x);
            StreamingNetwork s(net);
            const Frames live = streamed(s, net, x);
            EXPECT_LE(maxRelDiff(live, offline), 1e-6f) << "T " << T << " future " << net.future();
            worst = std::max(worst, maxRelDiff(live, offline));
            // A reset stream is a fresh one, bit for bit.
            s.reset();
            EXPECT_EQ(streamed(s, net, x), live);
        }
    }
    std::printf("streaming vs offline: max difference %.3g relative to the output's magnitude\n", worst);
}

TEST(NnStreaming, InterleavedStreamsAreIndependentAndKeepTheirLatency) {
    Network net(testTcn(2));
    randomise(net, 3);
    const Frames a = randomFrames(40, 5, 1), b = randomFrames(33, 5, 2);
    StreamingNetwork sa(net), sb(net);
    EXPECT_EQ(sa.latencyFrames(), 2);
    std::vector<float> ya, yb, out(3);
    auto keep = [&](std::vector<float>& y) { y.insert(y.end(), out.begin(), out.end()); };
    for (Eigen::Index t = 0; t < a.rows(); ++t) {
        if (sa.push(a.row(t).data(), out.data())) keep(ya);
        EXPECT_EQ(sa.emitted(), std::max<long>(0, sa.pushed() - 2));
        // Stream b gets 0, 1 or 2 frames per frame of a.
        for (int k = 0; k < int(t % 3) && sb.pushed() < b.rows(); ++k)
            if (sb.push(b.row(sb.pushed()).data(), out.data())) keep(yb);
    }
    while (sb.pushed() < b.rows())
        if (sb.push(b.row(sb.pushed()).data(), out.data())) keep(yb);
    while (sa.flush(out.data())) keep(ya);
    while (sb.flush(out.data())) keep(yb);
    ASSERT_EQ(ya.size(), size_t(a.rows() * 3));
    ASSERT_EQ(yb.size(), size_t(b.rows() * 3));
    EXPECT_LE(maxRelDiff(Eigen::Map<Frames>(ya.data(), a.rows(), 3), net.forward(a)), 1e-6f);
    EXPECT_LE(maxRelDiff(Eigen::Map<Frames>(yb.data(), b.rows(), 3), net.forward(b)), 1e-6f);
    EXPECT_THROW(sa.push(a.row(0).data(), out.data()), std::logic_error);  // after flush
}

TEST(NnStreaming, PushAndFlushDoNotAllocate) {
    if (!mp::test::kCanCountMallocs) GTEST_SKIP() << "malloc counting needs glibc";
    Network net(testTcn(2));
    randomise(net, 4);
    const Frames x = randomFrames(50, 5, 4);
    Frames y(50, 3);
    StreamingNetwork s(net);
    ASSERT_GT(mp::test::mallocsDuring([&] { StreamingNetwork other(net); }), 0);  // the counter works
    Eigen::VectorXf out(3);
    const long n = mp::test::mallocsDuring([&] {
        long k = 0;
        for (Eigen::Index t = 0; t < x.rows(); ++t)
            if (s.push(x.row(t).data(), out.data())) y.row(k++) = out;
        while (s.flush(out.data())) y.row(k++) = out;
        s.reset();
    });
    EXPECT_EQ(n, 0);
    EXPECT_LE(maxRelDiff(y, net.forward(x)), 1e-6f);
}

TEST(NnFile, F32RoundTripIsExactAndF16CostsLittle) {
    Network net(testTcn(1));
    randomise(net, 5);
    const Frames x = randomFrames(80, 5, 6);
    const Frames y = net.forward(x);
    mp::io::Container c32("test"), c16("test");
    net.save(c32, "enc/");
    net.save(c16, "enc/", mp::nn::WeightFormat::F16);
    auto reparse = [](const mp::io::Container& c) {
        const auto bytes = c.serialize();
        return std::make_pair(mp::io::Container::parse(bytes.data(), bytes.size()), bytes.size());
    };
    const auto [r32, size32] = reparse(c32);
    const auto [r16, size16] = reparse(c16);
    const Network back = Network::load(r32, "enc/");
    EXPECT_EQ(back.spec().future, 1);
    EXPECT_EQ(back.convCount(), net.convCount());
    for (int i = 0; i < net.convCount(); ++i) {
        EXPECT_EQ(back.conv(i).weights, net.conv(i).weights);
        EXPECT_EQ(back.conv(i).bias, net.conv(i).bias);
    }
    EXPECT_EQ(back.forward(x), y);
    const Network half = Network::load(r16, "enc/");
    float worstWeight = 0;
    for (int i = 0; i < net.convCount(); ++i)
        worstWeight = std::max(worstWeight, ((half.conv(i).weights - net.conv(i).weights).array().abs() /
                                             net.conv(i).weights.array().abs().max(6.2e-5f)).maxCoeff());
    EXPECT_LE(worstWeight, 1.f / 2048);  // f16's half-ulp, relative
    const float outErr = maxRelDiff(half.forward(x), y);
    EXPECT_LE(outErr, 5e-3f);
    EXPECT_LT(double(size16), 0.6 * double(size32));
    std::printf("f16: %zu bytes vs %zu (f32); output error %.3g relative to its magnitude\n", size16, size32,
                outErr);
}

TEST(NnFile, HalfPrecisionEdgeValuesRoundTrip) {
    Network net(specOf(1, {Layer::conv(1, 8)}));
    // Exactly representable in f16: zero, a subnormal, the smallest normal, the largest, a fraction.
    net.conv(0).weights.col(0) << 0, std::ldexp(1.f, -24), std::ldexp(3.f, -20), std::ldexp(1.f, -14), 65504,
        -1.5f, 0.333984375f, -2048;
    mp::io::Container c("test");
    net.save(c, "n/", mp::nn::WeightFormat::F16);
    EXPECT_EQ(Network::load(c, "n/").conv(0).weights, net.conv(0).weights);
    // Ties round to even: 1 + 2^-11 lies halfway between 1 and 1 + 2^-10.
    net.conv(0).weights(0, 0) = 1 + std::ldexp(1.f, -11);
    net.conv(0).weights(1, 0) = 1 + 3 * std::ldexp(1.f, -11);
    net.save(c, "n/", mp::nn::WeightFormat::F16);
    const Network back = Network::load(c, "n/");
    EXPECT_EQ(back.conv(0).weights(0, 0), 1.f);
    EXPECT_EQ(back.conv(0).weights(1, 0), 1 + std::ldexp(1.f, -9));
    net.conv(0).weights(0, 0) = 70000;
    EXPECT_THROW(net.save(c, "n/", mp::nn::WeightFormat::F16), std::invalid_argument);
}

TEST(NnFile, BadFilesAreRefusedNamingTheField) {
    Network net(mp::nn::tcnSpec(4, 6, 2, 2));
    randomise(net, 9);
    mp::io::Container good("test");
    net.save(good, "e/");
    auto refusal = [&](const std::function<void(mp::io::Container&)>& spoil) {
        mp::io::Container c = good;
        spoil(c);
        try {
            Network::load(c, "e/");
        } catch (const mp::io::FormatError& e) {
            return std::string(e.what());
        }
        return std::string("(loaded)");
    };
    auto layers = [&](mp::io::Container& c, int row, int field, int32_t value) {
        std::vector<int32_t> t = c.ints("e/layers");
        t[size_t(row * 6 + field)] = value;
        c.putInts("e/layers", t, {uint64_t(t.size() / 6), 6});
    };
    auto has = [](const std::string& message, const std::string& part) {
        return message.find(part) != std::string::npos ? ::testing::AssertionSuccess()
                                                       : ::testing::AssertionFailure() << message;
    };
    EXPECT_TRUE(has(refusal([](auto&) {}), "(loaded)"));
    EXPECT_TRUE(has(refusal([](auto& c) { c.setMeta("e/nn_version", "2"); }), "newer"));
    EXPECT_TRUE(has(refusal([](auto& c) { c.setMeta("e/inputs", "3.5"); }), "'e/inputs' is 3.5: it must be a whole number"));
    EXPECT_TRUE(has(refusal([](auto& c) { c.setMeta("e/inputs", "5"); }), "layer 0: in is 4"));
    EXPECT_TRUE(has(refusal([](auto& c) { c.setMeta("e/weights", "f8"); }), "'e/weights' is 'f8', expected f32 or f16"));
    // Rows: 0 conv 4->6, 1 residual (body 2), 2 conv 6->6 k3, 3 relu, 4 residual, 5 conv, 6 relu, 7 conv 6->2.
    EXPECT_TRUE(has(refusal([&](auto& c) { layers(c, 2, 2, 7); }), "keep the width"));
    EXPECT_TRUE(has(refusal([&](auto& c) { layers(c, 2, 1, 1 << 30); }), "in is 1073741824"));
    EXPECT_TRUE(has(refusal([&](auto& c) { layers(c, 1, 5, 40); }), "'e/layers' row 1: its body of 40 rows"));
    EXPECT_TRUE(has(refusal([&](auto& c) { layers(c, 0, 5, 1); }), "'e/layers' row 0: only a residual"));
    EXPECT_TRUE(has(refusal([&](auto& c) { layers(c, 3, 0, 99); }), "unknown kind 99"));
    EXPECT_TRUE(has(refusal([&](auto& c) { layers(c, 5, 4, -3); }), "dilation is -3"));
    EXPECT_TRUE(has(refusal([](auto& c) { c.putInts("e/layers", {1, 4, 6, 1, 1}); }), "'e/layers' is 5: expected a 2-D array"));
    EXPECT_TRUE(has(refusal([](auto& c) { c.putMatrix("e/conv1/w", Eigen::MatrixXf::Zero(6, 18)); }),
                    "'e/conv1/w' is 6 x 18: expected a 3-D array"));
    EXPECT_TRUE(has(refusal([](auto& c) { c.putInts("e/conv2/b", {1, 2, 3, 4, 5, 6}); }), "'e/conv2/b' has dtype i32, expected f32"));
    EXPECT_TRUE(has(refusal([](auto& c) {
                        mp::io::Array a = c.array("e/conv3/w");
                        const float nan = std::nanf("");
                        std::memcpy(a.bytes.data() + 4, &nan, 4);
                        c.put("e/conv3/w", a);
                    }),
                    "'e/conv3/w' has a NaN"));
    mp::io::Container empty("test");
    EXPECT_NE(mp::test::errorOf([&] { Network::load(empty, "e/"); }).find("no network under 'e/'"),
              std::string::npos);
}

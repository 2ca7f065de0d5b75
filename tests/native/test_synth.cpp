// Synthesis with the shipped model on real GRID speech: streaming equals
// offline when the look-ahead covers the utterance, look-ahead 0 is the
// back-constraint alone, chunking does not matter, bad input is refused.
#include <gtest/gtest.h>

#include <cmath>

#include "audio_test_util.hpp"
#include "io/atomic_file.hpp"
#include "synth/synthesizer.hpp"
#include "test_paths.hpp"

using mp::synth::Model;
using mp::synth::StreamingSynthesizer;
using mp::synth::SynthResult;

namespace {

std::string shippedModelPath() { return std::string(MP_SOURCE_DIR) + "/models/grid-s1.mpm"; }

const Model& shippedModel() {
    static const Model m = Model::load(shippedModelPath());
    return m;
}

// A held-out clip (see models/splits/test.txt).
const mp::media::AudioData& heldOutAudio() {
    static const mp::media::AudioData a = mp::test::gridAudio("bbaz4n");
    return a;
}

struct Streamed {
    Eigen::MatrixXf params;
    std::vector<int> indices;
};

Streamed stream(const Model& model, const mp::media::AudioData& a, int lookahead, int iterations,
                const std::vector<size_t>& chunks) {
    StreamingSynthesizer s(model, a.sampleRate, lookahead, iterations);
    std::vector<float> flat;
    Streamed out;
    auto collect = [&](const mp::synth::StreamFrame& f) {
        flat.insert(flat.end(), f.params, f.params + model.paramCount());
        out.indices.push_back(f.index);
    };
    size_t i = 0, k = 0;
    while (i < a.samples.size()) {
        const size_t n = std::min(chunks[k++ % chunks.size()], a.samples.size() - i);
        s.push(a.samples.data() + i, n, collect);
        i += n;
    }
    s.finish(collect);
    const auto T = Eigen::Index(out.indices.size());
    out.params = Eigen::Map<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        flat.data(), T, model.paramCount());
    return out;
}

}  // namespace

TEST(Synth, OfflineGivesOneFramePerVideoFrame) {
    const auto& a = heldOutAudio();
    const SynthResult r = mp::synth::synthesize(shippedModel(), a.samples.data(), a.samples.size(), a.sampleRate);
    EXPECT_EQ(r.frames(), int(std::floor(a.samples.size() / a.sampleRate / 0.04 + 1e-9)));
    EXPECT_EQ(r.landmarks.cols(), 136);
    EXPECT_TRUE(r.params.allFinite());
    EXPECT_TRUE(r.landmarks.allFinite());
    EXPECT_TRUE((r.variance.array() > 0).all());
    // Landmarks lie inside the video frame.
    const auto& aam = shippedModel().aam;
    for (Eigen::Index t = 0; t < r.landmarks.rows(); ++t)
        for (int p = 0; p < 68; ++p) {
            EXPECT_GT(r.landmarks(t, 2 * p), 0);
            EXPECT_LT(r.landmarks(t, 2 * p), aam.frameWidth());
            EXPECT_GT(r.landmarks(t, 2 * p + 1), 0);
            EXPECT_LT(r.landmarks(t, 2 * p + 1), aam.frameHeight());
        }
}

TEST(Synth, StreamingWithWholeUtteranceLookaheadEqualsOfflineA) {
    const auto& a = heldOutAudio();
    mp::synth::SynthOptions opt;
    opt.refineIterations = 10;
    const SynthResult offline =
        mp::synth::synthesize(shippedModel(), a.samples.data(), a.samples.size(), a.sampleRate, opt);
    for (const std::vector<size_t>& chunks : {std::vector<size_t>{1000}, {1, 128, 4096, 1000, 7}}) {
        // The largest look-ahead allowed (250 frames, 10 s) covers the held-out utterance.
        const Streamed s = stream(shippedModel(), a, mp::synth::kMaxLookahead, 10, chunks);
        ASSERT_EQ(s.params.rows(), offline.params.rows());
        EXPECT_LE((s.params - offline.params).cwiseAbs().maxCoeff(), 1e-5f);
    }
}

TEST(Synth, LookaheadZeroIsTheBackConstraintAlone) {
    const auto& a = heldOutAudio();
    mp::synth::SynthOptions opt;
    opt.refineIterations = 0;
    const SynthResult bc = mp::synth::synthesize(shippedModel(), a.samples.data(), a.samples.size(), a.sampleRate, opt);
    const Streamed s = stream(shippedModel(), a, 0, 20, {441});
    ASSERT_EQ(s.params.rows(), bc.params.rows());
    EXPECT_LE((s.params - bc.params).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST(Synth, StreamingIsChunkSizeInvariantAndInOrder) {
    const auto& a = heldOutAudio();
    const Streamed ref = stream(shippedModel(), a, 2, 10, {4096});
    for (int t = 0; t < int(ref.indices.size()); ++t) ASSERT_EQ(ref.indices[t], t);
    const Streamed other = stream(shippedModel(), a, 2, 10, {1, 128, 1000, 333});
    ASSERT_EQ(other.params.rows(), ref.params.rows());
    EXPECT_EQ((other.params - ref.params).cwiseAbs().maxCoeff(), 0.f);
}

TEST(Synth, SilenceAndClippingGiveFiniteFaces) {
    const double rate = 16000;
    std::vector<float> silence(size_t(rate * 2), 0.f), clipped(size_t(rate * 2));
    for (size_t i = 0; i < clipped.size(); ++i) clipped[i] = std::sin(2 * M_PI * 220 * i / rate) > 0 ? 1.f : -1.f;
    for (const auto* pcm : {&silence, &clipped}) {
        const SynthResult r = mp::synth::synthesize(shippedModel(), pcm->data(), pcm->size(), rate);
        EXPECT_EQ(r.frames(), 50);
        EXPECT_TRUE(r.params.allFinite());
        EXPECT_TRUE(r.landmarks.allFinite());
    }
}

TEST(Synth, AudioShorterThanOneFrameIsAClearError) {
    std::vector<float> pcm(100, 0.1f);
    try {
        mp::synth::synthesize(shippedModel(), pcm.data(), pcm.size(), 16000);
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("too short"), std::string::npos);
    }
}

TEST(Synth, ModelFilesOfAnotherKindOrVersionOrTruncatedAreRefused) {
    const auto bytes = mp::io::readFile(shippedModelPath());
    auto message = [](const std::function<void()>& f) -> std::string {
        try {
            f();
        } catch (const mp::io::FormatError& e) {
            return e.what();
        }
        return "";
    };
    // Truncated.
    EXPECT_NE(message([&] { Model::fromBytes(bytes.data(), bytes.size() / 2); }).find("truncated"),
              std::string::npos);
    // Another kind: a bare AAM container.
    mp::io::Container aamOnly(mp::aam::AamModel::kKind, mp::aam::AamModel::kVersion);
    shippedModel().aam.save(aamOnly, "aam/");
    const auto aamBytes = aamOnly.serialize();
    EXPECT_NE(message([&] { Model::fromBytes(aamBytes.data(), aamBytes.size()); }).find("expected 'mouthpiece-model'"),
              std::string::npos);
    // A newer model version.
    auto c = mp::io::Container::parse(bytes.data(), bytes.size());
    c.setMeta("kind_version", std::to_string(Model::kVersion + 1));
    const auto newer = c.serialize();
    EXPECT_NE(message([&] { Model::fromBytes(newer.data(), newer.size()); }).find("newer"), std::string::npos);
}

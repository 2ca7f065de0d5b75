// Synthesis with the shipped model on real GRID speech: one frame every
// 10 ms, streaming equals offline whatever the chunking, a frame comes out
// as soon as its future context is in, the paper's A and B at 25 Hz, bad
// input and old or broken model files refused.
#include <gtest/gtest.h>

#include <cmath>

#include "audio/mfcc.hpp"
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

Streamed stream(const Model& model, const mp::media::AudioData& a, const std::vector<size_t>& chunks) {
    StreamingSynthesizer s(model, a.sampleRate);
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

TEST(Synth, OfflineGivesOneFramePerFrontEndFrame) {
    const auto& a = heldOutAudio();
    const Model& model = shippedModel();
    const SynthResult r = mp::synth::synthesize(model, a.samples.data(), a.samples.size(), a.sampleRate);
    const auto fbank = mp::audio::computeMfcc(a.samples.data(), a.samples.size(), a.sampleRate, model.front.fbank);
    EXPECT_EQ(r.frames(), fbank.rows());
    EXPECT_DOUBLE_EQ(r.fps, 100.0);
    EXPECT_EQ(r.landmarks.cols(), 136);
    EXPECT_TRUE(r.params.allFinite());
    EXPECT_TRUE(r.landmarks.allFinite());
    EXPECT_TRUE((r.variance.array() > 0).all());
    // Landmarks lie inside the video frame.
    const auto& aam = model.aam;
    for (Eigen::Index t = 0; t < r.landmarks.rows(); ++t)
        for (int p = 0; p < 68; ++p) {
            EXPECT_GT(r.landmarks(t, 2 * p), 0);
            EXPECT_LT(r.landmarks(t, 2 * p), aam.frameWidth());
            EXPECT_GT(r.landmarks(t, 2 * p + 1), 0);
            EXPECT_LT(r.landmarks(t, 2 * p + 1), aam.frameHeight());
        }
}

TEST(Synth, RefinementAndViterbiWorkAtTheVideoRate) {
    const auto& a = heldOutAudio();
    const Model& model = shippedModel();
    const SynthResult bc = mp::synth::synthesize(model, a.samples.data(), a.samples.size(), a.sampleRate);
    for (auto init : {mp::synth::LatentInit::BackConstraint, mp::synth::LatentInit::Hmm}) {
        const SynthResult r =
            mp::synth::synthesize(model, a.samples.data(), a.samples.size(), a.sampleRate, {init, 5});
        EXPECT_DOUBLE_EQ(r.fps, 25.0);
        EXPECT_EQ(r.frames(), model.frameRates().videoFrames(bc.frames()));
        EXPECT_TRUE(r.params.allFinite());
    }
}

TEST(Synth, StreamingEqualsOfflineWhateverTheChunks) {
    const auto& a = heldOutAudio();
    const SynthResult offline = mp::synth::synthesize(shippedModel(), a.samples.data(), a.samples.size(), a.sampleRate);
    for (const std::vector<size_t>& chunks : {std::vector<size_t>{441}, {1, 128, 4096, 1000, 7}}) {
        const Streamed s = stream(shippedModel(), a, chunks);
        ASSERT_EQ(s.params.rows(), offline.params.rows());
        for (int t = 0; t < int(s.indices.size()); ++t) ASSERT_EQ(s.indices[t], t);
        // The same arithmetic in a different order (frame by frame, not batched).
        EXPECT_LE((s.params - offline.params).cwiseAbs().maxCoeff(), 1e-5f * offline.params.cwiseAbs().maxCoeff());
    }
    const Streamed one = stream(shippedModel(), a, {4096}), other = stream(shippedModel(), a, {1, 128, 1000, 333});
    EXPECT_EQ((other.params - one.params).cwiseAbs().maxCoeff(), 0.f);
}

TEST(Synth, AFrameComesOutOnceItsFutureContextHasArrived) {
    const Model& model = shippedModel();
    const double rate = 16000;
    StreamingSynthesizer s(model, rate);
    const double hop = model.front.fbank.frameShiftMs / 1000, window = model.front.fbank.frameLengthMs / 1000;
    EXPECT_DOUBLE_EQ(s.latencySeconds(), model.encoder.future() * hop + window);
    std::vector<float> pcm(size_t(rate * 2));
    for (size_t i = 0; i < pcm.size(); ++i) pcm[i] = 0.3f * float(std::sin(0.05 * double(i)) * std::sin(3e-4 * double(i)));
    int emitted = 0;
    auto count = [&](const mp::synth::StreamFrame&) { ++emitted; };
    for (size_t i = 0; i < pcm.size(); i += 160) {
        s.push(pcm.data() + i, 160, count);
        // Frame n starts at n hops and needs the audio up to its window's end
        // plus the encoder's future frames (the resampler may hold a few samples).
        const double heard = double(i + 160) / rate;
        const int due = int(std::floor((heard - s.latencySeconds() - 0.002) / hop + 1e-9)) + 1;
        const int possible = int(std::floor((heard - s.latencySeconds()) / hop + 1e-9)) + 1;
        ASSERT_GE(emitted, std::max(0, due)) << "after " << heard << " s";
        ASSERT_LE(emitted, std::max(0, possible)) << "after " << heard << " s";
    }
}

TEST(Synth, SilenceAndClippingGiveFiniteFaces) {
    const double rate = 16000;
    std::vector<float> silence(size_t(rate * 2), 0.f), clipped(size_t(rate * 2));
    for (size_t i = 0; i < clipped.size(); ++i) clipped[i] = std::sin(2 * M_PI * 220 * i / rate) > 0 ? 1.f : -1.f;
    for (const auto* pcm : {&silence, &clipped}) {
        const SynthResult r = mp::synth::synthesize(shippedModel(), pcm->data(), pcm->size(), rate);
        EXPECT_EQ(r.frames(), 198);  // 2 s: (2000 - 25) / 10 + 1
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
    // A model of the first version (MFCC at 25 Hz): retrain.
    auto v1 = mp::io::Container::parse(bytes.data(), bytes.size());
    v1.setMeta("kind_version", "1");
    const auto old = v1.serialize();
    EXPECT_NE(message([&] { Model::fromBytes(old.data(), old.size()); }).find("retrain"), std::string::npos);
    // A newer model version.
    auto c = mp::io::Container::parse(bytes.data(), bytes.size());
    c.setMeta("kind_version", std::to_string(Model::kVersion + 1));
    const auto newer = c.serialize();
    EXPECT_NE(message([&] { Model::fromBytes(newer.data(), newer.size()); }).find("newer"), std::string::npos);
}

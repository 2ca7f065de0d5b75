// The mouth's interior (aam/mouth_interior.hpp) on real GRID frames: the key
// ignores the head's pose and the face's size; an exemplar drawn at its own
// frame's lips gives back that frame's interior; the shipped model draws a
// sharper interior than its texture's grey band; faces carry the interior
// (a photo the model's, at its brightness; a video its own); files round-trip
// and bad interiors are refused with the field named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

#include "aam/image.hpp"
#include "aam/mouth_interior.hpp"
#include "face/corpus_aam.hpp"
#include "face/face_builder.hpp"
#include "io/container.hpp"
#include "media/audio_file.hpp"
#include "synth/face.hpp"
#include "synth/synthesizer.hpp"
#include "test_paths.hpp"
#include "video_test_util.hpp"

using namespace mp;
using aam::MouthInterior;

namespace {

std::string s1(const std::string& id) { return test::sharedDir() + "/data/grid-s1/video/" + id + ".mpg"; }
const std::string kHeldOut = "bbaz4n";  // in models/splits/test.txt

face::FaceTracker& tracker() {
    static face::FaceTracker t;
    return t;
}

const synth::Model& shipped() {
    static const synth::Model m = synth::Model::load(std::string(MP_SOURCE_DIR) + "/models/grid-s1.mpm");
    return m;
}

// A held-out clip's frames and tracked landmarks.
struct Clip {
    std::vector<aam::Image> frames;
    face::LandmarkTrack track;
};
const Clip& heldOut() {
    static const Clip c{face::readVideoFrames(s1(kHeldOut)), tracker().track(s1(kHeldOut))};
    return c;
}

float innerOpening(const aam::Shape& s) { return std::abs(s[2 * 66 + 1] - s[2 * 62 + 1]); }

// Mean squared Laplacian of luma inside the interior's raster (pixels whose 4 neighbours are inside too).
double detail(const Eigen::VectorXf& texture) {
    const aam::PiecewiseAffineWarp& w = MouthInterior::canonicalWarp();
    std::vector<float> luma(size_t(w.width()) * w.height(), -1);
    for (int i = 0; i < w.pixelCount(); ++i)
        luma[size_t(w.pixels()[size_t(i)])] = 0.299f * texture[3 * i] + 0.587f * texture[3 * i + 1] + 0.114f * texture[3 * i + 2];
    double sum = 0;
    long n = 0;
    for (int y = 1; y + 1 < w.height(); ++y)
        for (int x = 1; x + 1 < w.width(); ++x) {
            const auto at = [&](int dx, int dy) { return luma[size_t(y + dy) * w.width() + x + dx]; };
            if (at(0, 0) < 0 || at(-1, 0) < 0 || at(1, 0) < 0 || at(0, -1) < 0 || at(0, 1) < 0) continue;
            const double l = at(-1, 0) + at(1, 0) + at(0, -1) + at(0, 1) - 4 * at(0, 0);
            sum += l * l, ++n;
        }
    return n ? sum / double(n) : 0;
}

}  // namespace

TEST(MouthInterior, TheKeyIgnoresTheHeadsPoseAndTheFacesSize) {
    const Clip& c = heldOut();
    int checked = 0;
    for (long t = 0; t < c.track.frames(); t += 7) {
        if (!c.track.points.row(t).allFinite()) continue;
        const aam::Shape lm = c.track.points.row(t).transpose();
        const aam::Shape moved = aam::Similarity::fromScaleAngle(1.7f, 0.4f, 31, -12).apply(lm);
        EXPECT_LT((MouthInterior::key(moved) - MouthInterior::key(lm)).cwiseAbs().maxCoeff(), 1e-5f) << "frame " << t;
        ++checked;
    }
    EXPECT_GE(checked, 8);
    // And it tells an open mouth from a closed one: the lips' vertical spread in mouth widths.
    long open = 0, closed = 0;
    for (long t = 0; t < c.track.frames(); ++t) {
        if (!c.track.points.row(t).allFinite()) continue;
        const float o = innerOpening(c.track.points.row(t).transpose());
        if (open == 0 || o > innerOpening(c.track.points.row(open).transpose())) open = t;
        if (o < innerOpening(c.track.points.row(closed).transpose())) closed = t;
    }
    const auto spread = [&](long t) {
        const Eigen::VectorXf k = MouthInterior::key(c.track.points.row(t).transpose());
        return k[2 * 6 + 1] - k[2 * 2 + 1];  // point 66 below point 62
    };
    EXPECT_GT(spread(open), spread(closed) + 0.1f);
}

TEST(MouthInterior, AnExemplarDrawnAtItsOwnLipsGivesBackItsFramesInterior) {
    const Clip& c = heldOut();
    std::vector<MouthInterior::Sample> samples;
    std::vector<long> frameOf;
    for (long t = 0; t < c.track.frames(); ++t)
        if (c.track.points.row(t).allFinite()) {
            samples.push_back(MouthInterior::sample(c.frames[size_t(t)], c.track.points.row(t).transpose(), {}));
            frameOf.push_back(t);
        }
    const MouthInterior interior = aam::buildMouthInterior(samples, 12);
    ASSERT_EQ(interior.count(), 12);
    EXPECT_GT(interior.keyScale(), 0);
    int compared = 0;
    for (int k = 0; k < interior.count(); ++k) {
        // The sample this exemplar was made from (its key is one of the frames').
        size_t s = 0;
        while (s < samples.size() && (samples[s].key - interior.keys().row(k).transpose()).norm() > 0) ++s;
        ASSERT_LT(s, samples.size());
        const long t = frameOf[s];
        const aam::Shape lm = c.track.points.row(t).transpose();
        if (innerOpening(lm) < 4) continue;  // too thin to compare pixels
        std::array<int, MouthInterior::kBlend> index{};
        std::array<float, MouthInterior::kBlend> weight{};
        interior.choose(lm, index, weight);
        EXPECT_EQ(index[0], k);
        EXPECT_NEAR(weight[0] + weight[1] + weight[2], 1.f, 1e-5f);
        // Drawn over a grey picture at the frame's own lips, it is the real frame there.
        aam::Image drawn(c.frames[0].width, c.frames[0].height);
        std::fill(drawn.rgb.begin(), drawn.rgb.end(), uint8_t(128));
        const MouthInterior alone(std::vector<uint8_t>(interior.exemplars().begin() + k * interior.warp().textureSize(),
                                                       interior.exemplars().begin() + (k + 1) * interior.warp().textureSize()),
                                  interior.keys().row(k), interior.keyScale());
        alone.renderOver(lm, {}, drawn);
        std::vector<uint8_t> mask(size_t(drawn.width) * drawn.height, 0);
        for (size_t p = 0; p < mask.size(); ++p) mask[p] = drawn.rgb[3 * p] != 128 || drawn.rgb[3 * p + 1] != 128;
        EXPECT_GT(aam::psnr(c.frames[size_t(t)], drawn, mask), 30) << "exemplar " << k << ", frame " << t;
        ++compared;
    }
    EXPECT_GE(compared, 3);
}

TEST(MouthInterior, TheShippedModelDrawsTeethSharperThanItsTexture) {
    const synth::Model& m = shipped();
    ASSERT_TRUE(m.drawn().interior().has_value());
    EXPECT_GE(m.drawn().interior()->count(), 8);
    const media::AudioData audio = media::readAudio(s1(kHeldOut));
    const synth::SynthResult r = synth::synthesize(m, audio.samples.data(), audio.samples.size(), audio.sampleRate);
    aam::AamModel plain = m.drawn();
    plain.setInterior(std::nullopt);
    // The frames where the synthesised inner lips part most.
    std::vector<Eigen::Index> order(size_t(r.frames()));
    for (size_t i = 0; i < order.size(); ++i) order[i] = Eigen::Index(i);
    std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
        return innerOpening(r.landmarks.row(a).transpose()) > innerOpening(r.landmarks.row(b).transpose());
    });
    double with = 0, without = 0;
    for (int i = 0; i < 10; ++i) {
        const Eigen::VectorXf c = r.params.row(order[size_t(i)]).transpose();
        const aam::Shape lm = r.landmarks.row(order[size_t(i)]).transpose();
        with += detail(MouthInterior::sample(m.drawn().render(c), lm, {}).texture);
        without += detail(MouthInterior::sample(plain.render(c), lm, {}).texture);
    }
    EXPECT_GT(with, 2 * without) << "interior detail " << with / 10 << " with the exemplars, " << without / 10 << " without";
}

TEST(MouthInterior, APhotoTakesTheModelsInteriorAndAVideoItsOwn) {
    const std::string clip = test::sharedDir() + "/data/grid-multi/brbk7n.mpg";
    face::FaceReport report;
    const synth::Face video = face::faceFromVideo(clip, tracker(), report);
    synth::Face photo = video;
    photo.mouthFrames.clear();
    synth::Model a = shipped(), b = shipped();
    synth::attachFace(a, photo);
    synth::attachFace(b, video);
    const MouthInterior& source = *shipped().drawn().interior();
    ASSERT_TRUE(a.drawn().interior() && b.drawn().interior());
    EXPECT_EQ(a.drawn().interior()->exemplars(), source.exemplars());
    EXPECT_NE(a.drawn().interior()->gain(), source.gain());  // her brightness, not s1's
    EXPECT_LE(b.drawn().interior()->count(), int(video.mouthFrames.size()));
    EXPECT_NE(b.drawn().interior()->exemplars(), source.exemplars());
}

TEST(MouthInterior, RoundTripsThroughItsFileAndBadOnesAreRefused) {
    const MouthInterior& source = *shipped().drawn().interior();
    io::Container c("aam");
    source.save(c, "aam/interior/");
    const MouthInterior back = MouthInterior::load(io::Fields(c, "aam/interior/"));
    EXPECT_EQ(back.exemplars(), source.exemplars());
    EXPECT_EQ(back.keys(), source.keys());
    EXPECT_NEAR(back.keyScale(), source.keyScale(), 1e-6f * source.keyScale());

    const auto refusal = [&](const std::function<void(io::Container&)>& edit) {
        io::Container bad = c;
        edit(bad);
        return test::errorOf([&] { MouthInterior::load(io::Fields(bad, "aam/interior/")); });
    };
    EXPECT_EQ(refusal([](io::Container& b) { b.setMeta("aam/interior/width", "64"); }),
              "'aam/interior/width' is 64x32, this build draws 48x32");
    EXPECT_NE(refusal([](io::Container& b) { b.setMeta("aam/interior/key_scale", "nan"); }).find("key_scale"),
              std::string::npos);
    EXPECT_NE(refusal([&](io::Container& b) {
                  Eigen::MatrixXf k = source.keys();
                  k(0, 3) = std::numeric_limits<float>::infinity();
                  b.putMatrix("aam/interior/keys", k);
              }).find("'aam/interior/keys'"),
              std::string::npos);
    EXPECT_NE(refusal([&](io::Container& b) {
                  Eigen::MatrixXf k = source.keys().topRows(source.count() - 1);
                  b.putMatrix("aam/interior/keys", k);
              }).find("'aam/interior/exemplars'"),
              std::string::npos);
}

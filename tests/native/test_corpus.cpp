// Corpus container format, landmark CSVs, and the corpus builder's pure
// logic (gap interpolation, MFCC/frame alignment) on synthetic tracks.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "face/corpus_builder.hpp"
#include "io/atomic_file.hpp"
#include "io/corpus.hpp"
#include "io/landmarks_csv.hpp"
#include "test_paths.hpp"

using mp::face::FrameStatus;
using mp::io::Corpus;
using mp::io::CorpusClip;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

CorpusClip sampleClip(const std::string& id, int frames, bool withAam) {
    CorpusClip c;
    c.id = id;
    c.source = "videos/" + id + ".mpg";
    c.landmarks = Eigen::MatrixXf::Random(frames, 136) * 100.f + Eigen::MatrixXf::Constant(frames, 136, 150.f);
    c.usable.assign(frames, 1);
    c.detected.assign(frames, 1);
    c.landmarks.row(1).setConstant(kNaN);  // a missing frame
    c.usable[1] = c.detected[1] = 0;
    c.detected[2] = 0;  // an interpolated one
    c.mfcc = Eigen::MatrixXf::Random(frames, 13);
    if (withAam) c.aam = Eigen::MatrixXf::Random(frames, 7);
    return c;
}

Corpus sampleCorpus() {
    Corpus c;
    c.videoWidth = 360;
    c.videoHeight = 288;
    c.fps = 25;
    c.mfccPreset = "model";
    c.aamCentring = "clip";
    c.clips = {sampleClip("bbaf2n", 6, true), sampleClip("lwae8n", 4, false)};
    return c;
}

bool sameOrBothNaN(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
    if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
    for (Eigen::Index i = 0; i < a.size(); ++i)
        if (!(a.data()[i] == b.data()[i] || (std::isnan(a.data()[i]) && std::isnan(b.data()[i])))) return false;
    return true;
}

std::string saveError(const Corpus& c) {
    try {
        mp::io::corpusToContainer(c);
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(Corpus, RoundTripsThroughAFile) {
    const Corpus in = sampleCorpus();
    const std::string path = mp::test::tempPath("roundtrip.corpus");
    mp::io::saveCorpus(in, path);
    const Corpus out = mp::io::loadCorpus(path);
    EXPECT_EQ(out.videoWidth, 360);
    EXPECT_EQ(out.videoHeight, 288);
    EXPECT_EQ(out.fps, 25);
    EXPECT_EQ(out.mfccPreset, "model");
    EXPECT_EQ(out.aamCentring, "clip");
    ASSERT_EQ(out.clips.size(), 2u);
    for (size_t i = 0; i < 2; ++i) {
        const CorpusClip &a = in.clips[i], &b = out.clips[i];
        EXPECT_EQ(a.id, b.id);
        EXPECT_EQ(a.source, b.source);
        EXPECT_TRUE(sameOrBothNaN(a.landmarks, b.landmarks));
        EXPECT_TRUE(std::isnan(b.landmarks(1, 0)));
        EXPECT_EQ(a.mfcc, b.mfcc);
        EXPECT_EQ(a.aam, b.aam);
        EXPECT_EQ(a.usable, b.usable);
        EXPECT_EQ(a.detected, b.detected);
    }
    EXPECT_EQ(out.clips[1].aam.size(), 0);
    ASSERT_NE(out.find("lwae8n"), nullptr);
    EXPECT_EQ(out.find("lwae8n")->frames(), 4);
    EXPECT_EQ(out.find("nope"), nullptr);
    std::remove(path.c_str());
}

TEST(Corpus, WritesTheDocumentedLayout) {
    const auto c = mp::io::corpusToContainer(sampleCorpus());
    EXPECT_EQ(c.meta("kind"), "mouthpiece-corpus");
    EXPECT_EQ(c.meta("kind_version"), "1");
    EXPECT_EQ(c.meta("clips"), "bbaf2n,lwae8n");
    EXPECT_EQ(c.meta("source/bbaf2n"), "videos/bbaf2n.mpg");
    EXPECT_EQ(c.metaNumber("video_width"), 360);
    EXPECT_EQ(c.array("bbaf2n/landmarks").shape, (std::vector<uint64_t>{6, 136}));
    EXPECT_EQ(c.array("bbaf2n/usable").dtype, mp::io::DType::U8);
    EXPECT_EQ(c.array("bbaf2n/detected").shape, (std::vector<uint64_t>{6}));
    EXPECT_EQ(c.array("bbaf2n/mfcc").shape, (std::vector<uint64_t>{6, 13}));
    EXPECT_EQ(c.array("bbaf2n/aam").shape, (std::vector<uint64_t>{6, 7}));
    EXPECT_FALSE(c.has("lwae8n/aam"));
    EXPECT_EQ(c.meta("aam_centring"), "clip");
}

TEST(Corpus, FilesWithoutACentringEntryReadAsUncentred) {
    const auto full = mp::io::corpusToContainer(sampleCorpus());
    mp::io::Container old;  // as written before the entry existed
    for (const auto& [key, value] : full.allMeta())
        if (key != "aam_centring") old.setMeta(key, value);
    for (const auto& [name, array] : full.arrays()) old.put(name, array);
    EXPECT_EQ(mp::io::corpusFromContainer(old).aamCentring, "none");
}

TEST(Corpus, RejectsInconsistentClipsOnSave) {
    Corpus c = sampleCorpus();
    c.clips[0].landmarks.conservativeResize(Eigen::NoChange, 134);
    EXPECT_NE(saveError(c).find("134 columns"), std::string::npos);
    c = sampleCorpus();
    c.clips[0].usable.pop_back();
    EXPECT_NE(saveError(c).find("one entry per frame"), std::string::npos);
    c = sampleCorpus();
    c.clips[0].usable[1] = 1;  // usable but NaN
    EXPECT_NE(saveError(c).find("not finite"), std::string::npos);
    c = sampleCorpus();
    c.clips[0].usable[3] = 0;  // detected but not usable
    EXPECT_NE(saveError(c).find("detected but not usable"), std::string::npos);
    c = sampleCorpus();
    c.clips[1].mfcc.conservativeResize(3, Eigen::NoChange);
    EXPECT_NE(saveError(c).find("mfcc has 3 rows for 4 frames"), std::string::npos);
    c = sampleCorpus();
    c.clips[1].id = "a,b";
    EXPECT_NE(saveError(c).find("no ','"), std::string::npos);
    c = sampleCorpus();
    c.clips[1].id = c.clips[0].id;
    EXPECT_NE(saveError(c).find("appears twice"), std::string::npos);
    c = sampleCorpus();
    c.aamCentring = "session";
    EXPECT_NE(saveError(c).find("aam_centring"), std::string::npos);
}

TEST(Corpus, RejectsOtherKindsAndBrokenFilesOnLoad) {
    auto c = mp::io::corpusToContainer(sampleCorpus());
    c.putMatrix("lwae8n/mfcc", Eigen::MatrixXf::Zero(5, 13));  // rows no longer match the frames
    EXPECT_THROW(mp::io::corpusFromContainer(c), mp::io::FormatError);
    c = mp::io::corpusToContainer(sampleCorpus());
    c.setMeta("aam_centring", "session");
    EXPECT_THROW(mp::io::corpusFromContainer(c), mp::io::FormatError);
    mp::io::Container other("mouthpiece-model", 1);
    try {
        mp::io::corpusFromContainer(other);
        FAIL() << "a model file was accepted as a corpus";
    } catch (const mp::io::FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("expected 'mouthpiece-corpus'"), std::string::npos);
    }
}

TEST(LandmarksCsv, RoundTripsWithEmptyFieldsForMissingFrames) {
    Eigen::MatrixXf track(3, 136);
    for (Eigen::Index i = 0; i < track.size(); ++i) track.data()[i] = 0.25f * float(i) + 0.1f;
    track.row(1).setConstant(kNaN);
    const std::string text = mp::io::formatLandmarksCsv(track);
    EXPECT_EQ(text.substr(0, 20), "frame,x0,y0,x1,y1,x2");
    // The missing frame is "1" followed by 136 empty fields, never zeros.
    EXPECT_NE(text.find("\n1" + std::string(136, ',') + "\n"), std::string::npos);
    const std::string path = mp::test::tempPath("track.csv");
    mp::io::writeLandmarksCsv(path, track);
    const Eigen::MatrixXf back = mp::io::readLandmarksCsv(path);
    EXPECT_TRUE(sameOrBothNaN(track, back));  // floats round-trip exactly
    std::remove(path.c_str());
}

TEST(LandmarksCsv, NamesTheProblemInBadFiles) {
    auto errorOf = [](const std::string& text) {
        try {
            mp::io::parseLandmarksCsv(text, "t.csv");
        } catch (const mp::io::FormatError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(errorOf("").find("empty"), std::string::npos);
    EXPECT_NE(errorOf("frame,x,y\n").find("header"), std::string::npos);
    EXPECT_NE(errorOf("frame,x0,y0\n0,1\n").find("line 2: 2 fields"), std::string::npos);
    EXPECT_NE(errorOf("frame,x0,y0\n0,1,2\n2,1,2\n").find("expected 1"), std::string::npos);
    EXPECT_NE(errorOf("frame,x0,y0\n0,1,\n").find("all coordinates or none"), std::string::npos);
    EXPECT_NE(errorOf("frame,x0,y0\n0,1,abc\n").find("'abc' is not a finite number"), std::string::npos);
    EXPECT_EQ(mp::io::parseLandmarksCsv("frame,x0,y0\r\n0,1.5,-2\r\n").row(0), Eigen::RowVector2f(1.5f, -2.f));
}

TEST(GapFill, InterpolatesShortInnerGapsAndMarksTheRestUnusable) {
    // Frames: 0 missing (leading) | 1 D | 2-3 missing (short) | 4 R | 5-11 missing (long) | 12 D | 13 missing (trailing)
    const FrameStatus D = FrameStatus::Detected, R = FrameStatus::ReusedBox, N = FrameStatus::NoFace;
    const std::vector<FrameStatus> status = {N, D, N, N, R, N, N, N, N, N, N, N, D, N};
    Eigen::MatrixXf points = Eigen::MatrixXf::Constant(14, 4, kNaN);
    points.row(1) << 10, 20, 30, 40;
    points.row(4) << 40, 20, 0, 100;
    points.row(12) << 1, 2, 3, 4;
    const auto g = mp::face::fillGaps(points, status, 5);
    EXPECT_EQ(g.interpolated, 2);
    EXPECT_EQ(g.unusable, 1 + 7 + 1);
    EXPECT_EQ(g.usable, (std::vector<uint8_t>{0, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0}));
    EXPECT_EQ(g.detected, (std::vector<uint8_t>{0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0}));
    // One third and two thirds of the way from frame 1 to frame 4.
    EXPECT_TRUE(points.row(2).isApprox(Eigen::RowVector4f(20, 20, 20, 60)));
    EXPECT_TRUE(points.row(3).isApprox(Eigen::RowVector4f(30, 20, 10, 80)));
    EXPECT_TRUE(std::isnan(points(0, 0)) && std::isnan(points(8, 3)) && std::isnan(points(13, 0)));
    // With a larger limit the 7-frame gap is filled too.
    Eigen::MatrixXf again = Eigen::MatrixXf::Constant(14, 4, kNaN);
    again.row(1) = again.row(4) = again.row(12) = Eigen::RowVector4f(1, 1, 1, 1);
    EXPECT_EQ(mp::face::fillGaps(again, status, 7).interpolated, 9);
    EXPECT_EQ(mp::face::fillGaps(again, std::vector<FrameStatus>(14, N), 5).unusable, 14);
}

TEST(MfccAlignment, PadsAShortfallByRepeatingAndTruncatesExtra) {
    Eigen::MatrixXf m(73, 2);
    for (int t = 0; t < 73; ++t) m.row(t) << float(t), float(-t);
    Eigen::MatrixXf padded = m;
    EXPECT_EQ(mp::face::alignMfccToFrames(padded, 75, 3), 2);
    EXPECT_EQ(padded.rows(), 75);
    EXPECT_EQ(padded.row(74), m.row(72));
    EXPECT_EQ(padded.topRows(73), m);
    Eigen::MatrixXf cut = m;
    EXPECT_EQ(mp::face::alignMfccToFrames(cut, 70, 3), 0);
    EXPECT_EQ(cut, m.topRows(70));
    Eigen::MatrixXf tooShort = m;
    EXPECT_THROW(mp::face::alignMfccToFrames(tooShort, 80, 3), std::runtime_error);
}

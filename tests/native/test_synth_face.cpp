// Another person's face (synth/face.hpp, aam/retarget.hpp, face/face_builder.hpp)
// on real GRID clips of people the model never saw: a face from a video is
// its frame with the lips most nearly closed; a face from a photo has the
// tracker's landmarks; at the model's rest the retargeted face is the photo
// itself; driven by the person's own voice its mouth opens with the model's
// and with the person's tracked mouth; a small frontal portrait is found; bad
// pictures (no face, two faces, too small, cut off, a profile, a three-quarter
// view, too large) and bad face files are refused with the reason.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "aam/image.hpp"
#include "eval/metrics.hpp"
#include "face/corpus_aam.hpp"
#include "face/face_builder.hpp"
#include "io/atomic_file.hpp"
#include "io/container.hpp"
#include "media/audio_file.hpp"
#include "media/video_reader.hpp"
#include "synth/face.hpp"
#include "synth/synthesizer.hpp"
#include "test_paths.hpp"
#include "video_test_util.hpp"

using namespace mp;
using test::errorOf;

namespace {

const std::string kClip = "brbk7n";  // a woman of grid-multi
std::string multi(const std::string& id) { return test::sharedDir() + "/data/grid-multi/" + id + ".mpg"; }

face::FaceTracker& tracker() {
    static face::FaceTracker t;
    return t;
}

const synth::Model& model() {
    static const synth::Model m = synth::Model::load(std::string(MP_SOURCE_DIR) + "/models/grid-s1.mpm");
    return m;
}

aam::Image frame(const std::string& video, long index) { return face::frameImage(media::readFrame(video, index)); }

const synth::Face& videoFace() {
    static const synth::Face f = [] {
        face::FaceReport report;
        return face::faceFromVideo(multi(kClip), tracker(), report);
    }();
    return f;
}

Eigen::VectorXd opening(const Eigen::MatrixXf& landmarks) { return eval::mouthOpening(landmarks.cast<double>()); }

std::string photoError(const aam::Image& img) {
    face::FaceReport report;
    return errorOf([&] { face::faceFromPhoto(img, tracker(), report); });
}

}  // namespace

TEST(Face, FromAVideoTakesTheFrameWithTheLipsMostNearlyClosed) {
    face::FaceReport report;
    const synth::Face f = face::faceFromVideo(multi(kClip), tracker(), report);
    const face::LandmarkTrack track = tracker().track(multi(kClip));
    ASSERT_EQ(report.frames, track.frames());
    EXPECT_EQ(report.framesWithFace, track.frames());  // a face in every frame of this clip
    const Eigen::VectorXd open = opening(track.points);
    Eigen::Index least = 0;
    open.minCoeff(&least);
    EXPECT_EQ(report.chosenFrame, least);
    EXPECT_EQ(f.info.at("frame"), std::to_string(least));
    // The person's own mouth from frames spread from closed to open: all 75 of this clip hold
    // more than kMouthFrames, so that many, the most closed and the most open among them.
    EXPECT_EQ(long(f.mouthFrames.size()), face::kMouthFrames);
    EXPECT_EQ(report.mouthFrames, face::kMouthFrames);
    auto gap = [](const aam::Shape& lm) { return eval::mouthOpening(lm.transpose().cast<double>())[0]; };
    double lo = 1e9, hi = -1e9;
    for (const auto& m : f.mouthFrames) lo = std::min(lo, gap(m.landmarks)), hi = std::max(hi, gap(m.landmarks));
    EXPECT_NEAR(lo, open.minCoeff(), 1e-4);
    EXPECT_NEAR(hi, open.maxCoeff(), 1e-4);
    EXPECT_EQ(f.image.width % 2, 0);
    EXPECT_EQ(f.image.height % 2, 0);
}

TEST(Face, FromAPhotoHasTheTrackersLandmarks) {
    const face::LandmarkTrack track = tracker().track(multi(kClip));
    const aam::Image photo = frame(multi(kClip), 40);
    face::FaceReport report;
    const synth::Face f = face::faceFromPhoto(photo, tracker(), report);
    // The crop moved the points; their shape is the tracked frame's (within a
    // pixel: a small photo is searched at twice its size, so the detector's
    // box, where the shape predictor starts, differs a little).
    const Eigen::VectorXf tracked = track.points.row(40).transpose();
    const aam::Similarity s = aam::alignSimilarity(f.landmarks, tracked);
    EXPECT_NEAR(s.scale(), 1.0, 0.01);
    EXPECT_LT((s.apply(f.landmarks) - tracked).norm() / std::sqrt(68.0), 1.0);
}

TEST(Face, BadPicturesAreRefusedWithTheReason) {
    const aam::Image photo = frame(multi(kClip), 40);
    EXPECT_NE(photoError(aam::Image(320, 240)).find("no face found"), std::string::npos);
    EXPECT_NE(photoError(aam::tile({photo, frame(multi("lbax4n"), 40)}, 2)).find("2 faces found"), std::string::npos);
    // Scaled so that the eyes are 28 pixels apart.
    const face::LandmarkTrack track = tracker().track(multi(kClip));
    const Eigen::VectorXf lm = track.points.row(40).transpose();
    const float eyes = std::hypot(lm[2 * 45] - lm[2 * 36], lm[2 * 45 + 1] - lm[2 * 36 + 1]) * 0.8f;  // centres: ~0.8 of the corners'
    const float k = 28.f / eyes;
    const std::string small = photoError(aam::resized(photo, int(photo.width * k), int(photo.height * k)));
    EXPECT_NE(small.find("too small"), std::string::npos) << small;
    // The chin cut off by the bottom edge.
    const int chin = int(track.points(40, 2 * 8 + 1));
    EXPECT_NE(photoError(aam::crop(photo, 0, 0, photo.width, chin - 10)).find("cut off"), std::string::npos);

    // Strangers' portraits (tests/fixtures/portraits, CC0): a profile and a three-quarter view.
    const auto portrait = [](const std::string& name) {
        const std::vector<uint8_t> bytes = io::readFile(test::fixture("portraits/" + name));
        return aam::decodeImage(bytes.data(), bytes.size());
    };
    const std::string profile = photoError(portrait("profile-064.jpg"));
    EXPECT_NE(profile.find("no face found"), std::string::npos) << profile;
    EXPECT_NE(profile.find("a profile"), std::string::npos) << profile;
    const std::string turned = photoError(portrait("three-quarter-058.jpg"));
    EXPECT_NE(turned.find("turned to the side"), std::string::npos) << turned;

    // A file too large to decode is refused from its header.
    const std::string huge = test::tempPath("huge.png");
    aam::Image wide(1, 1);
    std::vector<uint8_t> png = aam::encodePng(wide);
    png[16] = 0, png[17] = 0, png[18] = 0x27, png[19] = 0x10;  // IHDR width 10000
    png[20] = 0, png[21] = 0, png[22] = 0x1f, png[23] = 0x40;  // height 8000
    io::writeFileAtomic(huge, png.data(), png.size());
    face::FaceReport report;
    const std::string tooLarge = errorOf([&] { face::faceFromFile(huge, tracker(), report); });
    EXPECT_NE(tooLarge.find("megapixels"), std::string::npos) << tooLarge;
    std::filesystem::remove(huge);

    // A video without a face.
    const std::string blue = test::makeVideo(
        "face-blue.mpg", {"-f", "lavfi", "-i", "color=c=blue:s=360x288:d=1:r=25", "-c:v", "mpeg1video"});
    EXPECT_NE(errorOf([&] { face::faceFromFile(blue, tracker(), report); }).find("no usable face in any of the video's 25"),
              std::string::npos);
}

// A small photo is searched at twice its size: a frontal portrait of 256 x 256
// (a stranger's, CC0) whose face dlib finds only there. Its landmarks lie as a
// face's do: eyes level and apart, the nose tip between them, the mouth below.
TEST(Face, ASmallFrontalPortraitIsFound) {
    const std::vector<uint8_t> bytes = io::readFile(test::fixture("portraits/frontal-071.jpg"));
    const aam::Image photo = aam::decodeImage(bytes.data(), bytes.size());
    const std::vector<Eigen::VectorXf> faces = tracker().facesIn(photo);
    ASSERT_EQ(faces.size(), 1u);
    const Eigen::VectorXf& lm = faces[0];
    const auto mean = [&](int first, int end) {
        Eigen::Vector2f c = Eigen::Vector2f::Zero();
        for (int i = first; i < end; ++i) c += Eigen::Vector2f(lm[2 * i], lm[2 * i + 1]);
        return Eigen::Vector2f(c / float(end - first));
    };
    const Eigen::Vector2f right = mean(36, 42), left = mean(42, 48), nose(lm[60], lm[61]), mouth = mean(48, 68);
    const float eyes = (left - right).norm();
    EXPECT_GT(eyes, 40);
    EXPECT_LT(std::abs(left.y() - right.y()), 0.2f * eyes);
    EXPECT_GT(nose.x(), right.x());
    EXPECT_LT(nose.x(), left.x());
    EXPECT_GT(mouth.y(), nose.y());
    face::FaceReport report;
    EXPECT_EQ(errorOf([&] { face::faceFromPhoto(photo, tracker(), report); }), "");
}

TEST(Face, AVideoWhoseFaceLeavesThePictureReportsTheGap) {
    // One second of an empty blue picture, then the clip: the face enters at frame 25.
    const std::string video = test::makeVideo(
        "face-enters.mkv", {"-f", "lavfi", "-i", "color=c=blue:s=360x288:d=1:r=25", "-i", multi(kClip), "-filter_complex",
                            "[0:v][1:v]concat=n=2:v=1:a=0[v]", "-map", "[v]", "-c:v", "ffv1"});
    face::FaceReport report;
    const synth::Face f = face::faceFromVideo(video, tracker(), report);
    EXPECT_EQ(report.frames, 100);
    EXPECT_EQ(report.framesWithFace, 75);
    ASSERT_FALSE(report.notes.empty());
    EXPECT_EQ(report.notes.front(), "no usable face in frames 0-24");
    EXPECT_GE(report.chosenFrame, 25);
    EXPECT_NE(report.summary().find("75 of 100 frames with a usable face"), std::string::npos) << report.summary();
}

TEST(Face, FileRoundTripsAndBadFilesAreRefused) {
    const synth::Face& f = videoFace();
    const std::vector<uint8_t> bytes = f.serialize();
    const synth::Face back = synth::Face::fromBytes(bytes.data(), bytes.size());
    EXPECT_EQ(back.image.rgb, f.image.rgb);
    EXPECT_EQ(back.landmarks, f.landmarks);
    EXPECT_EQ(back.info, f.info);
    ASSERT_EQ(back.mouthFrames.size(), f.mouthFrames.size());
    // The mouth frames are kept as JPEG: close, not equal.
    const auto& a = back.mouthFrames[7].image.rgb;
    const auto& b = f.mouthFrames[7].image.rgb;
    ASSERT_EQ(a.size(), b.size());
    double diff = 0;
    for (size_t i = 0; i < a.size(); ++i) diff += std::abs(int(a[i]) - int(b[i]));
    EXPECT_LT(diff / double(a.size()), 3.0);
    EXPECT_EQ(back.mouthFrames[7].landmarks, f.mouthFrames[7].landmarks);
    EXPECT_THROW(synth::Face::fromBytes(bytes.data(), bytes.size() / 2), io::FormatError);
    io::Container c = io::Container::parse(bytes.data(), bytes.size());
    Eigen::VectorXf outside = f.landmarks;
    outside[0] = -40;
    c.putVector("face/landmarks", outside);
    const auto bad = c.serialize();
    EXPECT_NE(errorOf([&] { synth::Face::fromBytes(bad.data(), bad.size()); }).find("point 0 lies outside"),
              std::string::npos);
    io::Container few = io::Container::parse(bytes.data(), bytes.size());
    few.setMeta("face/mouth_frames", "3");
    const auto fewBytes = few.serialize();
    EXPECT_NE(errorOf([&] { synth::Face::fromBytes(fewBytes.data(), fewBytes.size()); }).find("face/mouth_frames"),
              std::string::npos);
    io::Container wrongKind("mouthpiece-model", 2);
    const auto other = wrongKind.serialize();
    EXPECT_THROW(synth::Face::fromBytes(other.data(), other.size()), io::FormatError);
}

TEST(Face, AtTheModelsRestTheRetargetedFaceIsThePhoto) {
    synth::Face photoOnly = videoFace();
    photoOnly.mouthFrames.clear();
    synth::Model m = model();
    synth::attachFace(m, photoOnly);
    const Eigen::VectorXf rest = synth::restParams(m);
    EXPECT_LT((m.drawn().shapeFromParams(rest) - photoOnly.landmarks).cwiseAbs().maxCoeff(), 1e-2);
    Eigen::VectorXf photo(m.drawn().warp().textureSize());
    m.drawn().warp().sample(photoOnly.image, photoOnly.landmarks, photo.data());
    EXPECT_LT((m.drawn().textureFromParams(rest) - photo).cwiseAbs().maxCoeff(), 0.05);
    // The face is drawn in the photo's frame, over the photo.
    EXPECT_EQ(m.drawn().frameWidth(), photoOnly.image.width);
    EXPECT_EQ(m.drawn().background().rgb, photoOnly.image.rgb);

    // With the person's own mouth: the same photo outside the mouth region
    // (where the model's mouth changes nothing either), their mouth inside.
    synth::Model own = model();
    synth::attachFace(own, videoFace());
    const Eigen::VectorXf ownRest = own.drawn().textureFromParams(rest);
    const Eigen::MatrixXf& modelMouth = m.drawn().parts().textureBasis;
    double outside = 0, inside = 0;
    long n = 0;
    for (Eigen::Index i = 0; i < photo.size(); ++i) {
        const double d = std::abs(ownRest[i] - photo[i]);
        if (modelMouth.row(i).isZero(0)) outside = std::max(outside, d);
        else inside += d * d, ++n;
    }
    EXPECT_LT(outside, 0.05);
    EXPECT_GT(n, 0);
    EXPECT_LT(std::sqrt(inside / double(n)), 10.0) << "the own mouth at rest looks like the photo's";
}

TEST(Face, DrivenByThePersonsVoiceItsMouthFollowsTheModelAndThePersonsMouth) {
    synth::Model m = model();
    synth::attachFace(m, videoFace());
    const media::AudioData audio = media::readAudio(multi(kClip));
    const synth::SynthResult own = synth::synthesize(model(), audio.samples.data(), audio.samples.size(), audio.sampleRate);
    const synth::SynthResult drawn = synth::synthesize(m, audio.samples.data(), audio.samples.size(), audio.sampleRate);
    ASSERT_EQ(own.frames(), drawn.frames());
    EXPECT_EQ(own.params, drawn.params);  // the same motion
    EXPECT_GT(eval::pearson(opening(own.landmarks), opening(drawn.landmarks)), 0.98);
    // The avatar channels stay the model's speaker's.
    ASSERT_EQ(drawn.avatar.size(), own.avatar.size());
    EXPECT_EQ(drawn.avatar[100].blendshapes, own.avatar[100].blendshapes);

    // Against the person's own tracked mouth, at the video's 25 Hz (every 4th
    // 10 ms frame): as close as the model's own speaker's shape is (the
    // retargeting loses nothing), and clearly above chance.
    const face::LandmarkTrack track = tracker().track(multi(kClip));
    const Eigen::Index T = std::min<Eigen::Index>(track.frames(), drawn.frames() / 4);
    auto at25 = [&](const Eigen::MatrixXf& lm) {
        Eigen::MatrixXf out(T, lm.cols());
        for (Eigen::Index t = 0; t < T; ++t) out.row(t) = lm.row(4 * t + 2);
        return opening(out);
    };
    const Eigen::VectorXd real = opening(track.points.topRows(T));
    const double r = eval::pearson(at25(drawn.landmarks), real), rOwn = eval::pearson(at25(own.landmarks), real);
    std::printf("self-reenactment of %s: mouth-opening correlation %.3f (the model's own face %.3f) over %ld frames\n",
                kClip.c_str(), r, rOwn, long(T));
    EXPECT_NEAR(r, rOwn, 0.03);
    EXPECT_GT(r, 0.2);
}

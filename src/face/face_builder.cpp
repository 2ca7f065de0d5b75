#include "face/face_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "host/progress.hpp"
#include "io/atomic_file.hpp"
#include "media/video_reader.hpp"

namespace mp::face {

namespace {

// dlib's 68-point layout.
constexpr int kRightEye = 36, kLeftEye = 42, kNoseTip = 30;
constexpr int kInnerLips = 60;
// A frontal face has its nose tip between the eyes: at most this many eye
// distances off their midpoint (a three-quarter view is about 0.35).
constexpr float kMaxTurn = 0.25f;
// An inner-lip gap (in eye distances) above which a photo's mouth is open.
constexpr float kOpenMouth = 0.08f;
// Pixels the landmarks must keep from the picture's edge.
constexpr float kEdgeMargin = 2;

Eigen::Vector2f point(const Eigen::VectorXf& lm, int i) { return {lm[2 * i], lm[2 * i + 1]}; }

Eigen::Vector2f eyeCentre(const Eigen::VectorXf& lm, int first) {
    Eigen::Vector2f c = Eigen::Vector2f::Zero();
    for (int i = first; i < first + 6; ++i) c += point(lm, i);
    return c / 6;
}

float eyeDistance(const Eigen::VectorXf& lm) { return (eyeCentre(lm, kLeftEye) - eyeCentre(lm, kRightEye)).norm(); }

// The inner lips' gap in eye distances (0: closed).
float mouthGap(const Eigen::VectorXf& lm) {
    const float gap = ((point(lm, 61) - point(lm, 67)).norm() + (point(lm, 62) - point(lm, 66)).norm() +
                       (point(lm, 63) - point(lm, 65)).norm()) / 3;
    return gap / eyeDistance(lm);
}

// Why this face cannot be used, or empty.
std::string refusal(const Eigen::VectorXf& lm, int width, int height) {
    const float eyes = eyeDistance(lm);
    if (eyes < kMinEyeDistance)
        return "the face is too small: its eyes are " + std::to_string(int(std::lround(eyes))) +
               " pixels apart, at least " + std::to_string(kMinEyeDistance) + " are needed (use a larger or closer picture)";
    const Eigen::Vector2f mid = (eyeCentre(lm, kLeftEye) + eyeCentre(lm, kRightEye)) / 2;
    const Eigen::Vector2f across = (eyeCentre(lm, kLeftEye) - eyeCentre(lm, kRightEye)) / eyes;
    const float turn = (point(lm, kNoseTip) - mid).dot(across) / eyes;
    if (std::abs(turn) > kMaxTurn)
        return "the face is turned to the side: it must look into the camera";
    for (int i = 0; i < 68; ++i)
        if (lm[2 * i] < kEdgeMargin || lm[2 * i + 1] < kEdgeMargin || lm[2 * i] > width - 1 - kEdgeMargin ||
            lm[2 * i + 1] > height - 1 - kEdgeMargin)
            return "the face is cut off by the picture's edge";
    return {};
}

// The face with room around it (hair above, neck below), at most kFaceSide pixels on its long side.
synth::Face cropped(const aam::Image& img, const Eigen::VectorXf& lm) {
    const auto p = Eigen::Map<const Eigen::Matrix2Xf>(lm.data(), 2, 68);
    const Eigen::Vector2f lo = p.rowwise().minCoeff(), hi = p.rowwise().maxCoeff(), size = hi - lo;
    const int x0 = std::max(0, int(std::floor(lo.x() - 0.6f * size.x())));
    const int x1 = std::min(img.width, int(std::ceil(hi.x() + 0.6f * size.x())));  // landmarks stay inside: see refusal
    const int y0 = std::max(0, int(std::floor(lo.y() - 0.8f * size.y())));
    const int y1 = std::min(img.height, int(std::ceil(hi.y() + 0.4f * size.y())));
    synth::Face face;
    face.image = aam::crop(img, x0, y0, x1 - x0, y1 - y0);
    face.landmarks = lm;
    for (int i = 0; i < 68; ++i) face.landmarks[2 * i] -= float(x0), face.landmarks[2 * i + 1] -= float(y0);
    const int side = std::max(face.image.width, face.image.height);
    if (side > kFaceSide) {
        const double s = double(kFaceSide) / side;
        const int w = std::max(1, int(std::lround(face.image.width * s))), h = std::max(1, int(std::lround(face.image.height * s)));
        const float sx = float(w) / float(face.image.width), sy = float(h) / float(face.image.height);
        face.image = aam::resized(face.image, w, h);
        for (int i = 0; i < 68; ++i) {  // pixel centres at integers
            face.landmarks[2 * i] = (face.landmarks[2 * i] + 0.5f) * sx - 0.5f;
            face.landmarks[2 * i + 1] = (face.landmarks[2 * i + 1] + 0.5f) * sy - 0.5f;
        }
    }
    // Even sides: H.264 (yuv420p) renders need them.
    if (face.image.width % 2 || face.image.height % 2)
        face.image = aam::crop(face.image, 0, 0, face.image.width & ~1, face.image.height & ~1);
    return face;
}

aam::Image toImage(const media::RgbFrame& f) {
    aam::Image img(f.width, f.height);
    img.rgb = f.rgb;
    return img;
}

}  // namespace

std::string FaceReport::summary() const {
    std::string s;
    for (const auto& n : notes) s += n + "\n";
    if (kind == "video")
        s += std::to_string(framesWithFace) + " of " + std::to_string(frames) + " frames with a usable face; the face is frame " +
             std::to_string(chosenFrame) + " (lips most nearly closed)";
    else
        s += "one frontal face found";
    return s;
}

synth::Face faceFromPhoto(const aam::Image& photo, FaceTracker& tracker, FaceReport& report) {
    report = FaceReport{};
    report.kind = "photo";
    report.frames = 1;
    // Detection on at most 1600 pixels a side: a larger photo only costs time.
    aam::Image img = photo;
    const int side = std::max(img.width, img.height);
    if (side > 1600) {
        const double s = 1600.0 / side;
        img = aam::resized(img, std::max(1, int(std::lround(img.width * s))), std::max(1, int(std::lround(img.height * s))));
    }
    const std::vector<Eigen::VectorXf> faces = tracker.facesIn(img);
    if (faces.empty())
        throw FaceInputError("no face found: the photo must show one face looking into the camera (a profile, a face "
                             "turned away or one smaller than about 40 pixels is not found)");
    if (faces.size() > 1)
        throw FaceInputError(std::to_string(faces.size()) + " faces found: the photo must show one person (crop it to one face)");
    if (const std::string why = refusal(faces[0], img.width, img.height); !why.empty()) throw FaceInputError(why);
    report.framesWithFace = 1;
    if (mouthGap(faces[0]) > kOpenMouth)
        report.notes.push_back("the mouth is open in this photo: a face talks best from a photo with the lips closed "
                               "(the photo is its rest pose)");
    synth::Face face = cropped(img, faces[0]);
    face.info["source"] = "photo";
    return face;
}

synth::Face faceFromVideo(const std::string& path, FaceTracker& tracker, FaceReport& report) {
    report = FaceReport{};
    report.kind = "video";
    Progress progress("face: tracking", size_t(std::max(0L, media::probeVideo(path).frameCount)));
    const LandmarkTrack track = tracker.track(path, &progress);
    progress.finish();
    report.frames = track.frames();
    long best = -1, gapStart = -1;
    float bestGap = std::numeric_limits<float>::infinity();
    auto closeGap = [&](long end) {
        if (gapStart >= 0)
            report.notes.push_back("no usable face in frames " + std::to_string(gapStart) + "-" + std::to_string(end - 1));
        gapStart = -1;
    };
    std::string lastRefusal;
    for (long t = 0; t < track.frames(); ++t) {
        const Eigen::VectorXf lm = track.points.row(t).transpose();
        std::string why = track.status[size_t(t)] == FrameStatus::Detected ? refusal(lm, track.width, track.height)
                                                                            : "no face detected";
        if (!why.empty()) {
            if (gapStart < 0) gapStart = t;
            lastRefusal = why;
            continue;
        }
        closeGap(t);
        ++report.framesWithFace;
        if (const float g = mouthGap(lm); g < bestGap) bestGap = g, best = t;
    }
    closeGap(track.frames());
    if (best < 0)
        throw FaceInputError(track.frames() == 0 ? "the video has no frames"
                                                 : "no usable face in any of the video's " + std::to_string(track.frames()) +
                                                       " frames (" + lastRefusal + ")");
    report.chosenFrame = best;
    synth::Face face = cropped(toImage(media::readFrame(path, best)), track.points.row(best).transpose());
    face.info["source"] = "video";
    face.info["frame"] = std::to_string(best);
    return face;
}

synth::Face faceFromFile(const std::string& path, FaceTracker& tracker, FaceReport& report) {
    // A JPEG's size can come after up to 64 KiB of EXIF data.
    const std::vector<uint8_t> head = io::readFilePrefix(path, 256 * 1024);
    int w = 0, h = 0;
    if (!aam::imageSize(head.data(), head.size(), w, h)) {
        const bool png = head.size() >= 4 && head[0] == 0x89 && head[1] == 'P' && head[2] == 'N' && head[3] == 'G';
        const bool jpeg = head.size() >= 3 && head[0] == 0xFF && head[1] == 0xD8 && head[2] == 0xFF;
        if (png || jpeg) throw FaceInputError(path + ": a damaged image, or one too large to read");
        return faceFromVideo(path, tracker, report);
    }
    if (long(w) * h > kMaxPhotoPixels)
        throw FaceInputError(path + ": " + std::to_string(w) + "x" + std::to_string(h) + " pixels is more than " +
                             std::to_string(kMaxPhotoPixels >> 20) + " megapixels: scale the photo down");
    const std::vector<uint8_t> bytes = io::readFile(path, uint64_t(kMaxPhotoPixels) * 3);
    aam::Image photo;
    try {
        photo = aam::decodeImage(bytes.data(), bytes.size());
    } catch (const std::runtime_error& e) {
        throw FaceInputError(path + ": not a readable image (" + e.what() + ")");
    }
    return faceFromPhoto(photo, tracker, report);
}

}  // namespace mp::face

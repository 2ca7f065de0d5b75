#include "face/face_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "eval/metrics.hpp"
#include "face/corpus_aam.hpp"
#include "host/progress.hpp"
#include "io/atomic_file.hpp"
#include "media/video_reader.hpp"

namespace mp::face {

namespace {

// dlib's 68-point layout.
constexpr int kRightEye = 36, kLeftEye = 42, kNoseTip = 30;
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

// The inner lips' gap in eye distances (0: closed), as the evaluation measures it.
float mouthGap(const Eigen::VectorXf& lm) { return float(eval::mouthOpening(lm.transpose().cast<double>())[0]); }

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

// The landmarks' box grown by the given fractions of its size (left and
// right, above, below), cut to the picture, then scaled to at most `side`
// pixels on its long side; the landmarks follow.
aam::FaceFrame cropped(const aam::Image& img, const Eigen::VectorXf& lm, float across, float above, float below, int side) {
    const auto p = Eigen::Map<const Eigen::Matrix2Xf>(lm.data(), 2, 68);
    const Eigen::Vector2f lo = p.rowwise().minCoeff(), hi = p.rowwise().maxCoeff(), size = hi - lo;
    const int x0 = std::max(0, int(std::floor(lo.x() - across * size.x())));
    const int x1 = std::min(img.width, int(std::ceil(hi.x() + across * size.x())));  // landmarks stay inside: see refusal
    const int y0 = std::max(0, int(std::floor(lo.y() - above * size.y())));
    const int y1 = std::min(img.height, int(std::ceil(hi.y() + below * size.y())));
    aam::FaceFrame f{aam::crop(img, x0, y0, x1 - x0, y1 - y0), lm};
    for (int i = 0; i < 68; ++i) f.landmarks[2 * i] -= float(x0), f.landmarks[2 * i + 1] -= float(y0);
    const int longest = std::max(f.image.width, f.image.height);
    if (longest > side) {
        const double s = double(side) / longest;
        const int w = std::max(1, int(std::lround(f.image.width * s))), h = std::max(1, int(std::lround(f.image.height * s)));
        const float sx = float(w) / float(f.image.width), sy = float(h) / float(f.image.height);
        f.image = aam::resized(f.image, w, h);
        for (int i = 0; i < 68; ++i) {  // pixel centres at integers
            f.landmarks[2 * i] = (f.landmarks[2 * i] + 0.5f) * sx - 0.5f;
            f.landmarks[2 * i + 1] = (f.landmarks[2 * i + 1] + 0.5f) * sy - 0.5f;
        }
    }
    return f;
}

// The face with room around it (hair above, neck below), at most kFaceSide
// pixels on its long side, both sides even (H.264 renders need them).
synth::Face restFace(const aam::Image& img, const Eigen::VectorXf& lm) {
    aam::FaceFrame f = cropped(img, lm, 0.6f, 0.8f, 0.4f, kFaceSide);
    if (f.image.width % 2 || f.image.height % 2) f.image = aam::crop(f.image, 0, 0, f.image.width & ~1, f.image.height & ~1);
    synth::Face face;
    face.image = std::move(f.image);
    face.landmarks = std::move(f.landmarks);
    return face;
}

}  // namespace

std::string FaceReport::summary() const {
    std::string s;
    for (const auto& n : notes) s += n + "\n";
    if (kind == "video")
        s += std::to_string(framesWithFace) + " of " + std::to_string(frames) + " frames with a usable face; the face is frame " +
             std::to_string(chosenFrame) + " (lips most nearly closed), its mouth from " + std::to_string(mouthFrames) +
             " frames" + (mouthFrames ? "" : " (too few: the model's mouth is drawn)");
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
    synth::Face face = restFace(img, faces[0]);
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
    std::vector<std::pair<float, long>> usable;  // (mouth gap, frame)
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
        const float g = mouthGap(lm);
        usable.emplace_back(g, t);
        if (g < bestGap) bestGap = g, best = t;
    }
    closeGap(track.frames());
    if (best < 0)
        throw FaceInputError(track.frames() == 0 ? "the video has no frames"
                                                 : "no usable face in any of the video's " + std::to_string(track.frames()) +
                                                       " frames (" + lastRefusal + ")");
    report.chosenFrame = best;
    // The mouth frames: evenly spaced ranks of the mouth's gap, closed to open.
    std::sort(usable.begin(), usable.end());
    std::vector<long> keep;
    const size_t n = std::min(usable.size(), size_t(kMouthFrames));
    if (n >= aam::kMinMouthFrames)
        for (size_t k = 0; k < n; ++k) keep.push_back(usable[k * (usable.size() - 1) / std::max<size_t>(1, n - 1)].second);
    std::sort(keep.begin(), keep.end());
    keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
    synth::Face face;
    media::VideoReader video(path);
    media::RgbFrame frame;
    size_t next = 0;
    for (long t = 0; video.next(frame) && t <= std::max(best, keep.empty() ? 0L : keep.back()); ++t) {
        if (t == best) {
            const synth::Face rest = restFace(frameImage(frame), track.points.row(t).transpose());
            face.image = rest.image;
            face.landmarks = rest.landmarks;
        }
        if (next < keep.size() && keep[next] == t) {
            face.mouthFrames.push_back(cropped(frameImage(frame), track.points.row(t).transpose(), 0.1f, 0.1f, 0.1f, kMouthFrameSide));
            ++next;
        }
    }
    if (face.image.empty()) throw FaceInputError("the video ended before its frame " + std::to_string(best) + " could be read again");
    if (!face.mouthFrames.empty() && face.mouthFrames.size() < aam::kMinMouthFrames) face.mouthFrames.clear();
    report.mouthFrames = long(face.mouthFrames.size());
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

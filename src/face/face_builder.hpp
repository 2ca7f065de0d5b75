#pragma once
// A face file (synth/face.hpp) from a photo or a short video of one person
// facing the camera: dlib's landmarks, checked (one face, frontal, large
// enough, inside the picture), the picture cropped around the face. From a
// video, the frame with the lips most nearly closed (the face at rest that
// retargeting expects), and up to kMouthFrames frames spread from the most
// closed to the most open mouth, for the person's own mouth.
#include <stdexcept>
#include <string>
#include <vector>

#include "aam/image.hpp"
#include "face/landmarks.hpp"
#include "synth/face.hpp"

namespace mp::face {

// Input that cannot make a face: no face, two faces, a profile, too small...
struct FaceInputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct FaceReport {
    std::string kind;                  // "photo" or "video"
    long frames = 0, framesWithFace = 0;
    long chosenFrame = -1;             // video: the frame the face comes from
    long mouthFrames = 0;              // video: frames kept for the person's own mouth
    std::vector<std::string> notes;    // gaps without a face, frames refused and why
    std::string summary() const;       // for the console
};

constexpr int kMinEyeDistance = 30;        // pixels between the eye centres, at least
constexpr long kMaxPhotoPixels = 64L << 20;  // a photo's size, at most (decoded: 3 bytes a pixel)
constexpr int kFaceSide = 720;             // the face file's image, at most this on its long side
constexpr int kMouthFrames = 48;           // frames of the mouth kept from a video, at most
constexpr int kMouthFrameSide = 256;       // their crops, at most this on the long side

// Throw FaceInputError naming the problem.
synth::Face faceFromPhoto(const aam::Image& photo, FaceTracker& tracker, FaceReport& report);
// Shows its progress (frames tracked) on the console.
synth::Face faceFromVideo(const std::string& path, FaceTracker& tracker, FaceReport& report);
// A photo (any image stb reads: PNG, JPEG, ...) or a video (anything ffmpeg reads), told apart by content.
synth::Face faceFromFile(const std::string& path, FaceTracker& tracker, FaceReport& report);

}  // namespace mp::face

#pragma once
// 68-point facial landmarks per video frame with dlib: the HOG frontal face
// detector finds the face box, the iBUG 300-W shape predictor places the
// points inside it.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "aam/image.hpp"

namespace mp {
class Progress;
}

namespace mp::face {

// $MOUTHPIECE_DLIB_MODEL, else Debian's libdlib-data model.
std::string dlibModelPath();

enum class FrameStatus : uint8_t {
    Detected,   // the detector found the face in this frame
    ReusedBox,  // no detection; the shape predictor ran in a neighbouring frame's box
    NoFace,     // no detection and no detected neighbour close enough: no landmarks
};

struct LandmarkTrack {
    Eigen::MatrixXf points;           // [T, 136] pixels, x0, y0, ..., x67, y67; NaN rows for NoFace
    std::vector<FrameStatus> status;  // [T]
    std::vector<std::string> notes;   // e.g. "frame 17: no detection, reused box of frame 16"
    int width = 0, height = 0;
    double fps = 0;

    long frames() const { return long(status.size()); }
    long count(FrameStatus s) const;
};

struct TrackerOptions {
    // A frame without a detection borrows the box of the nearest detected
    // frame at most this many frames away (the earlier one when both exist).
    int maxBoxReuse = 3;
    // Look for the face first in a window around the previous frame's box,
    // the whole frame only when that fails: the detector's cost grows with
    // the area it scans, and a speaker's head moves little between frames.
    bool searchNearPrevious = true;
};

// Not thread-safe: use one tracker per thread. The ~100 MB shape predictor
// is loaded once per process and shared read-only between trackers.
class FaceTracker {
public:
    explicit FaceTracker(TrackerOptions options = {}, const std::string& modelPath = dlibModelPath());
    ~FaceTracker();
    FaceTracker(FaceTracker&&) noexcept;

    // Decodes and tracks the whole video, advancing `progress` (if given) a
    // frame at a time. Throws std::runtime_error for an unreadable video; a
    // video without a face gives NoFace frames, not an error.
    LandmarkTrack track(const std::string& videoPath, Progress* progress = nullptr);

    // Every frontal face of a still image, largest first, as 136 landmark
    // coordinates in its pixels. An image under 800 pixels on its long side is
    // searched at twice its size (the detector finds faces from about 80
    // pixels wide).
    std::vector<Eigen::VectorXf> facesIn(const aam::Image& image);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace mp::face

#pragma once
// Builds a training corpus from videos: per clip, dlib landmarks (cached on
// disk so a rerun does not track again), short face gaps interpolated, and
// the MFCCs of the clip's audio aligned to its video frames.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "face/landmarks.hpp"
#include "io/corpus.hpp"

namespace mp {
class Progress;
}

namespace mp::face {

// Usable/detected flags of a track after gap filling; see fillGaps.
struct GapFill {
    std::vector<uint8_t> usable, detected;
    long interpolated = 0, unusable = 0;
};

// Runs of NoFace frames of at most maxGap frames that have landmarks on both
// sides are filled in `points` by linear interpolation between those two
// frames. Longer runs, and runs at the start or end of the clip (nothing to
// interpolate towards), stay NaN and unusable.
GapFill fillGaps(Eigen::MatrixXf& points, const std::vector<FrameStatus>& status, int maxGap);

// MFCC rows aligned to `frames` video frames: rows beyond are dropped; a
// shortfall of up to maxPad rows is padded by repeating the last row (the
// audio track of a clip often ends a frame before its picture). Returns the
// number of rows padded; throws std::runtime_error for a larger shortfall.
int alignMfccToFrames(Eigen::MatrixXf& mfcc, Eigen::Index frames, int maxPad);

struct CorpusBuildOptions {
    std::string cacheDir;  // per-clip landmark cache; empty: no cache
    int maxGap = 5;        // longest face gap (frames) filled by interpolation
    int maxMfccPad = 3;    // frames of audio shortfall tolerated per clip
    TrackerOptions tracker;
    std::string mfccPreset = "model";  // audio::MfccConfig::preset name
};
// (AAM parameters, `<id>/aam`, are added to a built corpus by `mouthpiece aam project`.)

struct CorpusBuildReport {
    long frames = 0, detected = 0, reusedBox = 0, interpolated = 0, unusable = 0;
    long clipsFromCache = 0;
    long clipsMfccPadded = 0;                      // audio a frame or few shorter than the picture
    std::vector<std::string> noFaceClips;          // clips without a single usable frame
    std::vector<std::string> failed;               // "ID: reason", in input order
    std::vector<std::string> notes;                // MFCC padding, reused boxes, ...
    std::string summary() const;                   // multi-line, for the console
};

// Clip ids are the video file names without directory and extension (they
// must be unique). A clip that fails (unreadable, no audio, size differing
// from the first good clip) is reported and left out; if every clip fails,
// throws std::runtime_error with the reasons.
io::Corpus buildCorpus(const std::vector<std::string>& videos, const CorpusBuildOptions& options,
                       CorpusBuildReport& report, Progress* progress = nullptr);

// The cache file for a video's landmarks: named after the clip id and a hash
// of the path as given, the file's size and mtime, and the tracker options.
std::string landmarkCachePath(const std::string& cacheDir, const std::string& video, const TrackerOptions& options);

// Id of a clip: file name without directory and extension.
std::string clipIdOf(const std::string& videoPath);

}  // namespace mp::face

#pragma once
// One AAM's speech motion on another person's face. The source AAM (the
// training speaker's) describes a face by parameters c; the target is a photo
// of someone else with its 68 landmarks, taken as that person at rest. The
// result is an AAM over the same parameters, so anything that drives the
// source (the audio model) drives the new face without retraining:
//
//   shape(c)   = L + D (shape_S(c) - shape_S(rest))
//   texture(c) = photo texture + G m (texture_S(c) - texture_S(rest))
//
// L: the photo's landmarks. D: per point, the similarity that aligns the
// source's rest face onto the photo's (on the brows, eyes and nose, which do
// not move in speech), its scale multiplied for the mouth's points by the
// ratio of the two mouths' widths after that alignment. m: the mouth region
// (the outer lips grown by half a mouth width, fading to 0 over another
// half): the only place where the source's appearance changes (darkness,
// teeth, tongue) are carried over; everywhere else the face is the photo's
// own. G: the photo's brightness over the source's in that region (one gain
// for the three channels). Both maps are linear in c, so the result is an
// ordinary AAM.
//
// The texture frame is the source's scaled up to the photo's resolution (so
// the mouth interior's triangles keep the source's open-mouth area instead
// of the photo's closed lips), at most kMaxTextureScale times.
//
// Given frames of the same person speaking (from a video), the mouth region
// is instead their own appearance: a ridge regression of the region's
// texture on the mouth's 20 points over those frames (each aligned to the
// photo on the brows, eyes and nose), applied to the retargeted shape, so
// the teeth, tongue and lips are theirs.
//
// The mouth's interior (aam/mouth_interior.hpp) is, from a photo, the
// source's at the photo's brightness (the gain G); from frames, exemplars of
// the person's own.
#include <Eigen/Core>
#include <vector>

#include "aam/image.hpp"
#include "aam/model.hpp"
#include "aam/shape.hpp"

namespace mp::aam {

struct RetargetOptions {
    float maxTextureScale = 3;  // the texture frame's size over the source's, at most
    float ridge = 0.1f;         // the regression's penalty, in units of the mouth shapes' mean variance
    int interiorExemplars = 12;  // from the person's frames: their mouth's interior (aam/mouth_interior.hpp), as the CLI's default
};

constexpr size_t kMinMouthFrames = 8;  // the fewest frames of the person's own mouth retarget takes

// A frame of the person: the picture and its 68 landmarks in its pixels.
struct FaceFrame {
    Image image;
    Shape landmarks;
};

// Throws std::invalid_argument if the landmarks are not the source's point
// count, are not finite or degenerate (eyes at one place), or `rest` is not
// the source's parameter count.
// `mouthFrames` (at least 8, or none): the person speaking, for their own mouth.
AamModel retarget(const AamModel& source, const Eigen::VectorXf& rest, const Image& photo, const Shape& landmarks,
                  const RetargetOptions& options = {}, const std::vector<FaceFrame>& mouthFrames = {});

}  // namespace mp::aam

#pragma once
// A face to draw instead of the model's own speaker (.mpf): a photo of a
// person at rest (mouth closed or slightly open) and its 68 landmarks, made
// by `mouthpiece face` from a photo or a video; from a video also frames of
// the person speaking (cropped to the mouth), whose own mouth is then drawn. Any model's speech motion is
// carried onto it when it is attached (aam/retarget.hpp), so one face file
// serves every model and one model every face.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "aam/image.hpp"
#include "aam/model.hpp"
#include "aam/retarget.hpp"
#include "aam/shape.hpp"
#include "synth/model.hpp"

namespace mp::synth {

struct Face {
    static constexpr const char* kKind = "mouthpiece-face";
    static constexpr uint32_t kVersion = 1;
    static constexpr int kMaxSide = 2048;  // pixels; `mouthpiece face` crops and scales to far less
    static constexpr int kMaxMouthFrames = 256;

    aam::Image image;
    aam::Shape landmarks;  // 68 points in image pixels
    std::vector<aam::FaceFrame> mouthFrames;  // none, or at least 8 (aam/retarget.hpp)
    // Free-form provenance kept in the file's metadata under "info/" (source, frame, attribution).
    std::map<std::string, std::string> info;

    std::vector<uint8_t> serialize() const;
    void save(const std::string& path) const;  // atomic
    // Throw io::FormatError naming the problem: another kind or version, a
    // bad image, landmarks that are not 68 finite points inside it.
    static Face fromBytes(const uint8_t* data, size_t size);
    static Face load(const std::string& path);
};

// The parameters the model gives for silence: its speaker at rest.
Eigen::VectorXf restParams(const Model& model);

// The model's speech motion on the face: `model.drawnFace` becomes the
// retargeted AAM, which synthesis then draws and whose landmarks it returns.
// The avatar channels still follow the model's own speaker.
void attachFace(Model& model, const Face& face);

}  // namespace mp::synth

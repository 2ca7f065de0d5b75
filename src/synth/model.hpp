#pragma once
// The model file (.mpm): everything inference needs in one container — the
// audio front end (filterbank, live normalisation, VTLN), the encoder (the
// SGPLVM's back-constraint: normalised audio frames -> latent points), the
// SGPLVM's inference parts (GP predictors of audio, AAM parameters and
// dynamics, Viterbi states), the articulation gain, the AAM and the avatar
// channels' calibration.
#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "aam/model.hpp"
#include "gp/sgplvm_inference.hpp"
#include "nn/network.hpp"
#include "synth/avatar.hpp"
#include "synth/frame_rates.hpp"
#include "synth/front_end.hpp"

namespace mp::synth {

struct Model {
    static constexpr const char* kKind = "mouthpiece-model";
    // 2: log-mel front end at 10 ms and an encoder network (1: MFCC at 25 Hz and an MLP).
    static constexpr uint32_t kVersion = 2;
    static constexpr double kVideoFps = 25.0;  // the rate of the AAM training targets

    FrontEndConfig front;
    nn::Network encoder;          // front.dim() -> latent dimension, every frame
    gp::SgplvmInference sgplvm;   // audio GP over videoRateFeatures of the front end
    Eigen::VectorXf gain;         // per AAM parameter: predictions scaled about the mean (articulation)
    aam::AamModel aam;
    std::optional<AvatarCalibration> avatar;  // avatar channels' ranges (absent in models made before them)
    // Free-form provenance kept in the file's metadata under "info/"
    // (training clips, command, attribution).
    std::map<std::string, std::string> info;
    // Not in the file: another person's face to draw with this model's motion
    // (synth/face.hpp: attachFace). Synthesis then returns its landmarks.
    std::optional<aam::AamModel> drawnFace;
    const aam::AamModel& drawn() const { return drawnFace ? *drawnFace : aam; }

    void save(io::Container& c) const;
    void save(const std::string& path) const;  // atomic
    // Throw io::FormatError naming the problem for a file of another kind,
    // another version, or missing or inconsistent parts.
    static Model load(const io::Container& c);
    static Model load(const std::string& path);
    static Model fromBytes(const uint8_t* data, size_t size);

    int paramCount() const { return aam.paramCount(); }
    int landmarkCount() const { return aam.pointCount(); }
    double fps() const { return 1.0 / front.frameSeconds(); }  // frames per second of the encoder's output
    FrameRates frameRates() const { return FrameRates::of(front.fbank, kVideoFps); }
};

}  // namespace mp::synth

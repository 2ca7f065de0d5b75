#pragma once
// The model file (.mpm): everything inference needs in one container — the
// MFCC configuration, the running normalisation's prior, the SGPLVM's
// inference parts (back-constraint, GP predictors, Viterbi states) and the AAM.
#include <cstdint>
#include <map>
#include <string>

#include "aam/model.hpp"
#include "audio/mfcc.hpp"
#include "audio/normalize.hpp"
#include "gp/sgplvm_inference.hpp"

namespace mp::synth {

struct Model {
    static constexpr const char* kKind = "mouthpiece-model";
    static constexpr uint32_t kVersion = 1;

    audio::MfccConfig mfcc;
    audio::RunningCmvnParams cmvn;
    gp::SgplvmInference sgplvm;
    aam::AamModel aam;
    // Free-form provenance kept in the file's metadata under "info/"
    // (training clips, command, attribution).
    std::map<std::string, std::string> info;

    void save(io::Container& c) const;
    void save(const std::string& path) const;  // atomic
    // Throw io::FormatError naming the problem for a file of another kind,
    // a newer version, or missing or inconsistent parts.
    static Model load(const io::Container& c);
    static Model load(const std::string& path);
    static Model fromBytes(const uint8_t* data, size_t size);

    int paramCount() const { return aam.paramCount(); }
    int landmarkCount() const { return aam.pointCount(); }
};

}  // namespace mp::synth

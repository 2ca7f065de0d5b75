#include "audio/speech_gate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "audio/meta_number.hpp"
#include "io/checked.hpp"
#include "io/container.hpp"

namespace mp::audio {

void SpeechGateParams::validate() const {
    if (!(std::isfinite(marginDb) && marginDb > 0.0f))
        throw std::invalid_argument("SpeechGateParams: marginDb must be positive and finite");
    if (!(std::isfinite(floorRiseDbPerFrame) && floorRiseDbPerFrame >= 0.0f))
        throw std::invalid_argument("SpeechGateParams: floorRiseDbPerFrame must be >= 0 and finite");
}

void SpeechGateParams::save(io::Container& c, const std::string& prefix) const {
    c.setMeta(prefix + "/margin_db", exactNumberText(marginDb));
    c.setMeta(prefix + "/floor_rise_db_per_frame", exactNumberText(floorRiseDbPerFrame));
}

SpeechGateParams SpeechGateParams::load(const io::Container& c, const std::string& prefix) {
    const io::Fields f(c, prefix + "/");
    SpeechGateParams p;
    p.marginDb = static_cast<float>(f.real("margin_db", 0.0, 1000.0));
    p.floorRiseDbPerFrame = static_cast<float>(f.real("floor_rise_db_per_frame", 0.0, 1000.0));
    try {
        p.validate();
    } catch (const std::invalid_argument& e) {
        throw io::FormatError(prefix + ": " + e.what());
    }
    return p;
}

SpeechGate::SpeechGate(const SpeechGateParams& params) : params_(params) { params_.validate(); }

bool SpeechGate::push(float levelDb) {
    floor_ = started_ ? std::min(levelDb, floor_ + params_.floorRiseDbPerFrame) : levelDb;
    started_ = true;
    return levelDb > floor_ + params_.marginDb;
}

void SpeechGate::reset() { started_ = false; }

float SpeechGate::levelDb(const float* logMel, int n) {
    const float top = *std::max_element(logMel, logMel + n);
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += std::exp(static_cast<double>(logMel[i] - top));
    return static_cast<float>(10.0 / std::log(10.0) * (top + std::log(sum)));
}

}  // namespace mp::audio

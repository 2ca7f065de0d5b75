#include "audio/pcm.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace mp::audio {

void validateSampleRate(double rate, const char* what) {
    if (!(std::isfinite(rate) && rate >= kMinSampleRate && rate <= kMaxSampleRate))
        throw std::invalid_argument(std::string(what) + ": sample rate " + std::to_string(rate) +
                                    " Hz is outside the supported range 8000..96000 Hz");
}

void validateFinite(const float* samples, size_t n, size_t offset) {
    for (size_t i = 0; i < n; ++i) {
        if (!std::isfinite(samples[i]))
            throw std::invalid_argument("PCM sample " + std::to_string(offset + i) + " is " +
                                        (std::isnan(samples[i]) ? "NaN" : "infinite") +
                                        "; audio samples must be finite floats in [-1, 1]");
        if (std::abs(samples[i]) > kMaxSampleMagnitude) {
            char value[32];
            std::snprintf(value, sizeof value, "%g", double(samples[i]));
            throw std::invalid_argument("PCM sample " + std::to_string(offset + i) + " is " + value +
                                        ", far outside [-1, 1]: audio samples must be floats in [-1, 1] (integer "
                                        "samples must be scaled first, e.g. int16 / 32768)");
        }
    }
}

void downmixAppend(const float* interleaved, size_t frames, int channels, std::vector<float>& mono, size_t offset) {
    if (channels < 1)
        throw std::invalid_argument("downmixToMono: channel count " + std::to_string(channels) + " must be >= 1");
    validateFinite(interleaved, frames * static_cast<size_t>(channels), offset * static_cast<size_t>(channels));
    const size_t at = mono.size();
    mono.resize(at + frames);
    const float scale = 1.0f / static_cast<float>(channels);
    for (size_t f = 0; f < frames; ++f) {
        const float* frame = interleaved + f * static_cast<size_t>(channels);
        float sum = 0.0f;
        for (int c = 0; c < channels; ++c) sum += frame[c];
        mono[at + f] = channels == 1 ? sum : sum * scale;
    }
}

std::vector<float> downmixToMono(const float* interleaved, size_t frames, int channels) {
    std::vector<float> mono;
    downmixAppend(interleaved, frames, channels, mono);
    return mono;
}

}  // namespace mp::audio

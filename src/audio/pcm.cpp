#include "audio/pcm.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace mp::audio {

void validateSampleRate(double rate, const char* what) {
    if (!(std::isfinite(rate) && rate >= kMinSampleRate && rate <= kMaxSampleRate))
        throw std::invalid_argument(std::string(what) + ": sample rate " + std::to_string(rate) +
                                    " Hz is outside the supported range 8000..96000 Hz");
}

void validateFinite(const float* samples, size_t n, size_t offset) {
    for (size_t i = 0; i < n; ++i)
        if (!std::isfinite(samples[i]))
            throw std::invalid_argument("PCM sample " + std::to_string(offset + i) + " is " +
                                        (std::isnan(samples[i]) ? "NaN" : "infinite") +
                                        "; audio samples must be finite floats in [-1, 1]");
}

std::vector<float> downmixToMono(const float* interleaved, size_t frames, int channels) {
    if (channels < 1)
        throw std::invalid_argument("downmixToMono: channel count " + std::to_string(channels) + " must be >= 1");
    validateFinite(interleaved, frames * static_cast<size_t>(channels));
    std::vector<float> mono(frames);
    const float scale = 1.0f / static_cast<float>(channels);
    for (size_t f = 0; f < frames; ++f) {
        const float* frame = interleaved + f * static_cast<size_t>(channels);
        float sum = 0.0f;
        for (int c = 0; c < channels; ++c) sum += frame[c];
        mono[f] = channels == 1 ? sum : sum * scale;
    }
    return mono;
}

}  // namespace mp::audio

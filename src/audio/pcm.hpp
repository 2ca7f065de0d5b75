#pragma once
// Checks and conversions on raw PCM before analysis. Every entry point of the
// audio front end validates here, so bad input fails with one clear message.
#include <cstddef>
#include <vector>

namespace mp::audio {

// Input sample rates the front end accepts (inclusive). Below 8 kHz speech
// loses the formants the features describe; above 96 kHz nothing is gained.
constexpr double kMinSampleRate = 8000.0;
constexpr double kMaxSampleRate = 96000.0;

// Throws std::invalid_argument unless rate is finite and in [8000, 96000] Hz.
// `what` names the source in the message (e.g. a file path).
void validateSampleRate(double rate, const char* what = "audio");

// Throws std::invalid_argument naming the first NaN or infinite sample.
// `offset` is added to the reported index (position within the whole stream).
void validateFinite(const float* samples, size_t n, size_t offset = 0);

// Averages the channels of interleaved PCM (frames x channels) into mono.
// Throws std::invalid_argument if channels < 1 or the samples are not finite.
std::vector<float> downmixToMono(const float* interleaved, size_t frames, int channels);

}  // namespace mp::audio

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

// Float PCM is in [-1, 1]; a little over is clipping, far over (beyond this)
// is a format mistake (integer samples passed as floats) that would overflow
// the analysis, so it is refused.
constexpr float kMaxSampleMagnitude = 16.0f;

// Throws std::invalid_argument naming the first NaN, infinite or far
// out-of-range (|x| > kMaxSampleMagnitude) sample. `offset` is added to the
// reported index (position within the whole stream).
void validateFinite(const float* samples, size_t n, size_t offset = 0);

// Averages the channels of interleaved PCM (frames x channels) into mono.
// Throws std::invalid_argument if channels < 1 or the samples are not finite.
std::vector<float> downmixToMono(const float* interleaved, size_t frames, int channels);
// The same, appended to `mono` (so a long file can be read in blocks and held
// once); `offset` numbers the first frame in messages.
void downmixAppend(const float* interleaved, size_t frames, int channels, std::vector<float>& mono,
                   size_t offset = 0);

}  // namespace mp::audio

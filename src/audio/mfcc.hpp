#pragma once
// Mel-frequency cepstral coefficients, streaming and offline, one code path.
//
// Per analysis frame (as Kaldi's compute-mfcc-feats): scale the [-1, 1] input
// (to int16 units by default), remove the DC offset, take the raw log energy,
// pre-emphasise, window, zero-pad to a power of two, power spectrum (KissFFT),
// triangular mel filterbank, log, DCT-II (orthonormal), liftering, and
// optionally replace c0 by the raw log energy. Analysis frames are only
// taken where they fit entirely (Kaldi's snip-edges=true).
//
// 25 Hz video-rate features (blockMs > 0, the `model()` preset): the stream is
// cut into consecutive blocks of blockMs (40 ms = one 25 fps video frame).
// Block t yields one vector from the analysis frames that lie entirely inside
// [t*blockMs, (t+1)*blockMs): their log-mel energies (and log energies) are
// averaged, then DCT'd and liftered. Averaging logs before the DCT is the
// same as averaging the cepstra (the DCT is linear) and keeps the 25 Hz vector
// a smoothed spectral envelope of exactly that video frame's audio, so vector t
// is ready 40 ms after its block starts (plus, for non-16 kHz input, the
// resampler's look-ahead, 2.5 ms at 44.1 kHz) and a clip of duration D gives
// floor(D / 40 ms) vectors: 75 for 3.00 s of audio. (The MP2 tracks of the
// GRID .mpg files decode to 2.978 s, 114 frames of 1152 samples, so they give
// 74 for the 75 video frames; pad the audio to the video's length to get 75.)
// The model preset has no deltas: they would need future blocks, and temporal
// context is the model's job.
//
// Deltas (deltaOrder 1 or 2) follow Kaldi's add-deltas (regression over
// +-deltaWindow frames, edge frames replicated); they delay each vector by
// deltaOrder * deltaWindow frames, and the last ones come out at finish().
#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace mp::io {
class Container;
}

namespace mp::audio {

enum class Window { Povey, Hamming, Hann };
const char* windowName(Window w);
Window windowFromName(const std::string& name);  // throws std::invalid_argument

struct MfccConfig {
    double sampleRate = 16000.0;  // analysis rate; input is resampled to it
    double frameLengthMs = 25.0;
    double frameShiftMs = 10.0;
    double blockMs = 0.0;         // > 0: one vector per block (see above); 0: per analysis frame
    float inputScale = 32768.0f;  // [-1, 1] floats -> int16 units, as Kaldi reads WAVs
    bool removeDcOffset = true;
    double preemphasis = 0.97;
    Window window = Window::Povey;
    bool roundToPowerOfTwo = true;
    int numMelBins = 23;
    double lowFreq = 20.0;
    double highFreq = 0.0;        // <= 0: offset from the Nyquist frequency
    int numCeps = 13;
    double cepstralLifter = 22.0; // 0: no liftering
    bool useEnergy = true;        // c0 := log energy
    bool rawEnergy = true;        // energy before pre-emphasis and window (Kaldi)
    double energyFloor = 0.0;     // > 0: log energy floored at log(energyFloor)
    int deltaOrder = 0;           // 0, 1 (deltas) or 2 (deltas and delta-deltas)
    int deltaWindow = 2;

    // Kaldi compute-mfcc-feats defaults, with dither 0 (there is no dither).
    static MfccConfig kaldi();
    // The animation model's features: 25 Hz, one vector per 40 ms video frame
    // from three 25 ms frames 7.5 ms apart inside it, mel bins up to 7 kHz
    // (inside the resampler's pass band, so 16 kHz and 44.1 kHz recordings
    // give the same features), energy as c0, no deltas.
    static MfccConfig model();
    static MfccConfig preset(const std::string& name);  // "kaldi" or "model"

    int dim() const { return numCeps * (1 + deltaOrder); }
    double vectorPeriodSeconds() const;  // time between output vectors
    void validate() const;               // throws std::invalid_argument naming the field

    // Stored as metadata `<prefix>/<field>` in the container.
    void save(io::Container& c, const std::string& prefix) const;
    static MfccConfig load(const io::Container& c, const std::string& prefix);
};

// Streaming extractor: feed mono float PCM at `inputRate` in chunks of any
// size; the frames are bit-identical whatever the chunking. Buffers are
// allocated at construction; push() allocates only to grow `out`.
class MfccExtractor {
public:
    MfccExtractor(const MfccConfig& config, double inputRate);
    ~MfccExtractor();
    MfccExtractor(MfccExtractor&&) noexcept;
    MfccExtractor& operator=(MfccExtractor&&) noexcept;

    // Appends every completed vector (dim() floats each) to `out`.
    // Throws std::invalid_argument on NaN/Inf samples.
    void push(const float* pcm, size_t n, std::vector<float>& out);
    // Ends the stream (flushes resampler look-ahead and pending deltas).
    void finish(std::vector<float>& out);

    int dim() const;
    size_t framesEmitted() const;
    const MfccConfig& config() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Offline: all vectors of a buffer (rows = frames, cols = dim()), computed by
// an MfccExtractor fed the whole buffer then finished.
Eigen::MatrixXf computeMfcc(const float* pcm, size_t n, double inputRate, const MfccConfig& config);

}  // namespace mp::audio

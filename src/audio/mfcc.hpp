#pragma once
// Mel-frequency cepstral coefficients or log mel filterbank energies,
// streaming and offline, one code path.
//
// Per analysis frame (as Kaldi's compute-mfcc-feats): scale the [-1, 1] input
// (to int16 units by default), remove the DC offset, take the raw log energy,
// pre-emphasise, window, zero-pad to a power of two, power spectrum (KissFFT),
// triangular mel filterbank (optionally VTLN-warped, see mel_bank.hpp), log,
// DCT-II (orthonormal), liftering, and optionally replace c0 by the raw log
// energy. Analysis frames are only taken where they fit entirely (Kaldi's
// snip-edges=true).
//
// Log-mel output (output = LogMel, the `fbank()` preset; Kaldi's
// compute-fbank-feats): the log filterbank energies themselves, before the
// DCT; with useEnergy the log energy comes first (numMelBins + 1 values).
//
// Several warps from one analysis (VTLP copies in training, the candidates
// of online VTLN): an extractor given K warps frames, windows and transforms
// each analysis frame once and applies K mel banks; each output frame is then
// K vectors, warp by warp, each equal to what a single-warp extractor at that
// warp gives.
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

enum class FeatureOutput { Mfcc, LogMel };
const char* featureOutputName(FeatureOutput o);                 // "mfcc", "log_mel"
FeatureOutput featureOutputFromName(const std::string& name);  // throws std::invalid_argument

struct MfccConfig {
    // Bounds validate() holds every configuration to (a loaded file too).
    static constexpr double kMaxFrameMs = 1000.0;  // frame length, shift, block
    static constexpr int kMaxMelBins = 256;
    static constexpr int kMaxDeltaWindow = 32;
    FeatureOutput output = FeatureOutput::Mfcc;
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
    // VTLN: warp factor and the inflection cut-offs (Hz), which must lie
    // strictly inside lowFreq..highFreq (Kaldi's default vtln-high is 500 Hz
    // below Nyquist; 6500 Hz suits every preset here).
    double vtlnWarp = 1.0;
    double vtlnLow = 100.0;
    double vtlnHigh = 6500.0;
    int numCeps = 13;             // MFCC only, as is the lifter
    double cepstralLifter = 22.0; // 0: no liftering
    bool useEnergy = true;        // MFCC: c0 := log energy; log-mel: log energy first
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
    // Log mel filterbank energies every 10 ms for strangers' voices and low
    // latency: 40 bins over 20-7000 Hz (inside the resampler's pass band, so
    // 16 kHz and 44.1 kHz recordings give the same features), 25 ms Povey
    // windows, no energy; otherwise Kaldi's compute-fbank-feats defaults.
    static MfccConfig fbank();
    static MfccConfig preset(const std::string& name);  // "kaldi", "model" or "fbank"

    // Values per static vector (before deltas), and per output vector.
    int staticDim() const { return output == FeatureOutput::Mfcc ? numCeps : numMelBins + (useEnergy ? 1 : 0); }
    int dim() const { return staticDim() * (1 + deltaOrder); }
    double vectorPeriodSeconds() const;  // time between output vectors
    double resolvedHighFreq() const;     // highFreq in Hz (<= 0 counts from Nyquist)
    void validate() const;               // throws std::invalid_argument naming the field
    // Throws std::invalid_argument unless `warp` is in [0.5, 2] and keeps the
    // warp function's inflection points in order inside the mel range.
    void validateWarp(double warp) const;

    // Stored as metadata `<prefix>/<field>` in the container. Files written
    // before a field existed load with its default: MFCC output, warp 1,
    // cut-offs 100 and 6500 Hz.
    void save(io::Container& c, const std::string& prefix) const;
    static MfccConfig load(const io::Container& c, const std::string& prefix);
};

// Streaming extractor: feed mono float PCM at `inputRate` in chunks of any
// size; the frames are bit-identical whatever the chunking. Buffers are
// allocated at construction; push() allocates only to grow `out`.
class MfccExtractor {
public:
    // One vector per frame, at config.vtlnWarp.
    MfccExtractor(const MfccConfig& config, double inputRate);
    // numWarps() = warps.size() vectors per frame, one per warp in this order
    // (config.vtlnWarp is not used). Each warp must pass config.validateWarp.
    MfccExtractor(const MfccConfig& config, double inputRate, const std::vector<double>& warps);
    ~MfccExtractor();
    MfccExtractor(MfccExtractor&&) noexcept;
    MfccExtractor& operator=(MfccExtractor&&) noexcept;

    // Appends every completed frame (numWarps() vectors of dim() floats) to
    // `out`. Throws std::invalid_argument on NaN/Inf samples.
    void push(const float* pcm, size_t n, std::vector<float>& out);
    // Ends the stream (flushes resampler look-ahead and pending deltas).
    void finish(std::vector<float>& out);

    int dim() const;       // floats per vector
    int numWarps() const;  // vectors per frame
    size_t framesEmitted() const;
    const MfccConfig& config() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Offline: all vectors of a buffer (rows = frames, cols = dim()), computed by
// an MfccExtractor fed the whole buffer then finished.
Eigen::MatrixXf computeMfcc(const float* pcm, size_t n, double inputRate, const MfccConfig& config);

// Offline at several warps from one analysis: one matrix per warp (frames x
// dim()), each equal to computeMfcc with config.vtlnWarp set to that warp.
std::vector<Eigen::MatrixXf> computeMfccAtWarps(const float* pcm, size_t n, double inputRate,
                                                const MfccConfig& config, const std::vector<double>& warps);

}  // namespace mp::audio

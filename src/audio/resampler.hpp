#pragma once
// Streaming sample-rate conversion to the analysis rate.
//
// Filter: a Kaiser-windowed sinc, evaluated as a rational polyphase FIR
// (output/input = L/M in lowest terms; one set of taps per output phase,
// so there is no interpolation between table entries and no drift).
//   Nyquist      fN = min(in, out) / 2               (8 kHz for 16 kHz output)
//   pass band    0 .. 0.875 fN                       (0 .. 7 kHz)
//   transition   0.875 fN .. fN                      (7 .. 8 kHz)
//   cut-off      0.9375 fN (the -6 dB point)         (7.5 kHz)
//   window       Kaiser, beta 7.857 (designed for 80 dB stop band)
//   taps         K = even ceil((80 - 8) / (2.285 * 2 pi * 0.125 fN / in)) per
//                output sample: 222 at 44.1 kHz, 242 at 48 kHz, 482 at 96 kHz
// Measured (tests/native/test_audio_resampler.cpp; tones every 125 Hz from
// 8 kHz to the input Nyquist, inputs 22.05, 44.1, 48 and 96 kHz): stop-band
// attenuation at least 81.4 dB (the test asserts 80 dB); tones at 1 kHz and
// at 95% of the pass-band edge pass within 0.01 dB.
// Each tap row is normalised to unit DC gain. The filter is linear-phase and
// centred, so output sample n is aligned with input time n/out exactly; the
// price is a look-ahead of K/2 input samples (2.5 ms at 44.1 kHz).
// Equal rates pass samples through unchanged (no filtering), so 16 kHz input
// is analysed exactly as given.
//
// Memory: L x K float taps: 160 x 222 (142 kB) at 44.1 kHz, 1 x 242 at
// 48 kHz; a rate sharing few factors with 16000 (e.g. 44101 Hz) needs up to
// 16000 rows (about 14 MB).
//
// Streaming: output depends only on the input sequence, never on how it was
// chunked (the dot products use one fixed summation order), so chunked input
// gives bit-identical output. Memory is fixed at construction; push() and
// finish() do not allocate except to grow `out`.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "audio/sliding_buffer.hpp"

namespace mp::audio {

class Resampler {
public:
    // Rates are rounded to whole Hz and validated (8..96 kHz in; any positive out).
    explicit Resampler(double inputRate, double outputRate = 16000.0);

    // Consumes n input samples and appends every output sample that can now
    // be computed to `out`.
    void push(const float* in, size_t n, std::vector<float>& out);

    // Ends the stream: the input is taken to continue with silence, and the
    // remaining outputs are appended, for ceil(inputCount * out / in) in all.
    // push() after finish() throws std::logic_error.
    void finish(std::vector<float>& out);

    // An upper bound on the samples one push of n input samples appends.
    size_t maxOutputFor(size_t n) const;

    bool passThrough() const { return L_ == M_; }
    int tapsPerPhase() const { return taps_; }
    double inputRate() const { return static_cast<double>(inRate_); }
    double outputRate() const { return static_cast<double>(outRate_); }

private:
    void produce(std::vector<float>& out);
    void append(const float* in, size_t n, std::vector<float>& out);  // null in: silence

    int64_t inRate_, outRate_;
    int64_t L_, M_;                 // out/in = L/M
    int taps_ = 0, half_ = 0;       // K taps, K/2 each side of the output time
    std::vector<float> phaseTaps_;  // L rows of K taps
    SlidingBuffer input_;
    int64_t received_ = 0;          // real input samples so far
    int64_t nextOut_ = 0;           // index of the next output sample
    bool finished_ = false;
};

}  // namespace mp::audio

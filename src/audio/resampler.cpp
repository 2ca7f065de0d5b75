#include "audio/resampler.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "audio/pcm.hpp"

namespace mp::audio {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kStopBandDb = 80.0;
constexpr double kPassEdge = 0.875;  // pass band ends at this fraction of the Nyquist rate
constexpr size_t kBlock = 4096;      // input samples buffered per step

// Modified Bessel function of the first kind, order 0 (power series).
double besselI0(double x) {
    double sum = 1.0, term = 1.0;
    const double q = x * x / 4.0;
    for (int k = 1; k < 64 && term > 1e-17 * sum; ++k) {
        term *= q / (static_cast<double>(k) * k);
        sum += term;
    }
    return sum;
}

double sinc(double x) { return x == 0.0 ? 1.0 : std::sin(kPi * x) / (kPi * x); }

// Fixed-order dot product: eight interleaved partial sums, so the compiler may
// vectorise it without reassociating, and the result never depends on alignment.
float dot(const float* a, const float* b, int n) {
    float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    int i = 0;
    for (; i + 8 <= n; i += 8)
        for (int k = 0; k < 8; ++k) acc[k] += a[i + k] * b[i + k];
    for (int k = 0; i < n; ++i, ++k) acc[k] += a[i] * b[i];
    return ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
}

}  // namespace

Resampler::Resampler(double inputRate, double outputRate)
    : inRate_(std::llround(inputRate)), outRate_(std::llround(outputRate)) {
    validateSampleRate(inputRate, "resampler input");
    if (!(outputRate >= 1.0 && std::isfinite(outputRate)))
        throw std::invalid_argument("resampler: output rate must be positive");
    const int64_t g = std::gcd(inRate_, outRate_);
    L_ = outRate_ / g;
    M_ = inRate_ / g;
    if (passThrough()) return;

    const double nyquist = 0.5 * static_cast<double>(std::min(inRate_, outRate_));
    const double fin = static_cast<double>(inRate_);
    const double transition = (1.0 - kPassEdge) * nyquist;
    const double cutoff = (kPassEdge + 1.0) / 2.0 * nyquist;
    const double beta = 0.1102 * (kStopBandDb - 8.7);
    const double length = (kStopBandDb - 8.0) / (2.285 * 2.0 * kPi * transition / fin);
    half_ = static_cast<int>(std::ceil(length / 2.0));
    taps_ = 2 * half_;

    // Row `phase` holds the kernel for output times phase/L past an input
    // sample `base`; tap i weights input base + 1 - half + i at distance
    // tau = phase/L + half - 1 - i.
    phaseTaps_.resize(static_cast<size_t>(L_) * taps_);
    const double i0beta = besselI0(beta);
    std::vector<double> h(taps_);
    for (int64_t phase = 0; phase < L_; ++phase) {
        float* row = &phaseTaps_[static_cast<size_t>(phase) * taps_];
        double sum = 0.0;
        for (int i = 0; i < taps_; ++i) {
            const double tau = static_cast<double>(phase) / L_ + half_ - 1 - i;
            const double r = tau / half_;
            const double w = r * r < 1.0 ? besselI0(beta * std::sqrt(1.0 - r * r)) / i0beta : 0.0;
            h[i] = 2.0 * cutoff / fin * sinc(2.0 * cutoff / fin * tau) * w;
            sum += h[i];
        }
        for (int i = 0; i < taps_; ++i) row[i] = static_cast<float>(h[i] / sum);
    }
    // Inputs before the stream are silence: pre-fill the taps that reach back.
    input_ = SlidingBuffer(static_cast<size_t>(taps_ + M_ / L_ + 2) + kBlock, -(half_ - 1));
    input_.append(nullptr, static_cast<size_t>(half_ - 1));
}

size_t Resampler::maxOutputFor(size_t n) const {
    if (passThrough()) return n;
    return static_cast<size_t>((static_cast<int64_t>(n) + half_ + 1) * L_ / M_ + 2);
}

void Resampler::produce(std::vector<float>& out) {
    const int64_t limit = received_ * L_;  // outputs at input times before the real end
    for (;;) {
        const int64_t t = nextOut_ * M_;
        const int64_t base = t / L_;
        if (base + half_ >= input_.end() || (finished_ && t >= limit)) break;
        const float* row = &phaseTaps_[static_cast<size_t>(t % L_) * taps_];
        out.push_back(dot(row, input_.at(base + 1 - half_), taps_));
        ++nextOut_;
    }
    input_.discardBefore((nextOut_ * M_) / L_ + 1 - half_);  // no later output reaches these
}

void Resampler::append(const float* in, size_t n, std::vector<float>& out) {
    while (n > 0) {
        const size_t took = input_.append(in, n);
        n -= took;
        if (in) in += took;
        produce(out);
    }
}

void Resampler::push(const float* in, size_t n, std::vector<float>& out) {
    if (finished_) throw std::logic_error("Resampler::push after finish()");
    if (passThrough()) {
        out.insert(out.end(), in, in + n);
        received_ += static_cast<int64_t>(n);
        return;
    }
    received_ += static_cast<int64_t>(n);
    append(in, n, out);
}

void Resampler::finish(std::vector<float>& out) {
    if (finished_) return;
    finished_ = true;
    if (passThrough()) return;
    append(nullptr, static_cast<size_t>(half_ + 1), out);  // silence past the end
}

}  // namespace mp::audio

// The anti-aliasing resampler: stop-band attenuation, pass band, timing, streaming.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "audio/resampler.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<float> tone(double freq, double rate, double seconds, double amplitude = 0.5) {
    std::vector<float> x(static_cast<size_t>(seconds * rate));
    for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(amplitude * std::sin(2.0 * kPi * freq * i / rate));
    return x;
}

std::vector<float> resampleAll(const std::vector<float>& in, double inRate, double outRate = 16000.0) {
    mp::audio::Resampler r(inRate, outRate);
    std::vector<float> out;
    r.push(in.data(), in.size(), out);
    r.finish(out);
    return out;
}

// RMS away from the ends (where the signal starts and stops abruptly).
double steadyRms(const std::vector<float>& x) {
    const size_t skip = x.size() / 10;
    double s = 0.0;
    for (size_t i = skip; i < x.size() - skip; ++i) s += double(x[i]) * x[i];
    return std::sqrt(s / (x.size() - 2 * skip));
}

double gainDb(double freq, double inRate) {
    const double amplitude = 0.5;
    return 20.0 * std::log10(steadyRms(resampleAll(tone(freq, inRate, 0.5, amplitude), inRate)) / (amplitude / std::sqrt(2.0)));
}

TEST(Resampler, StopBandAttenuatedByAtLeast80dB) {
    // From the new Nyquist (8 kHz) up, as stated in resampler.hpp.
    for (double inRate : {44100.0, 48000.0, 22050.0, 96000.0}) {
        double worst = -1e9;
        for (double f = 8000.0; f < inRate / 2; f += 125.0) worst = std::max(worst, gainDb(f, inRate));
        std::printf("input %.0f Hz: worst stop-band gain %.1f dB\n", inRate, worst);
        EXPECT_LT(worst, -80.0) << "input rate " << inRate;
    }
}

TEST(Resampler, PassBandTonesPass) {
    for (double inRate : {44100.0, 48000.0, 8000.0, 11025.0}) {
        EXPECT_NEAR(gainDb(1000.0, inRate), 0.0, 0.01) << inRate;
        const double edge = 0.875 * std::min(inRate, 16000.0) / 2.0 * 0.95;  // just inside the pass band
        EXPECT_NEAR(gainDb(edge, inRate), 0.0, 0.01) << inRate << " Hz in, tone " << edge;
    }
}

TEST(Resampler, OutputIsTimeAlignedWithInput) {
    // Linear-phase and centred: output n is the input signal at time n / 16000.
    const double f = 440.0, inRate = 44100.0;
    const auto out = resampleAll(tone(f, inRate, 1.0), inRate);
    ASSERT_EQ(out.size(), 16000u);
    double maxErr = 0.0;
    for (size_t n = 200; n < out.size() - 200; ++n)
        maxErr = std::max(maxErr, std::abs(out[n] - 0.5 * std::sin(2.0 * kPi * f * n / 16000.0)));
    EXPECT_LT(maxErr, 1e-3);
}

TEST(Resampler, OutputLengthIsCeilOfScaledInput) {
    EXPECT_EQ(resampleAll(std::vector<float>(132300, 0.1f), 44100.0).size(), 48000u);
    EXPECT_EQ(resampleAll(std::vector<float>(131328, 0.1f), 44100.0).size(), 47648u);  // ceil(131328*160/441)
    EXPECT_EQ(resampleAll(std::vector<float>(1001, 0.1f), 8000.0).size(), 2002u);
}

TEST(Resampler, EqualRatesPassThroughUnchanged) {
    const auto x = tone(3000.0, 16000.0, 0.1);
    EXPECT_EQ(resampleAll(x, 16000.0), x);
}

TEST(Resampler, ChunkedInputIsBitIdentical) {
    std::vector<float> x = tone(300.0, 44100.0, 1.0);
    for (size_t i = 0; i < x.size(); ++i) x[i] += 0.3f * std::sin(0.37f * static_cast<float>(i * i % 1000));  // broadband
    const auto whole = resampleAll(x, 44100.0);
    for (size_t chunk : {1, 7, 128, 1000, 4096, 10000}) {
        mp::audio::Resampler r(44100.0);
        std::vector<float> out;
        for (size_t i = 0; i < x.size(); i += chunk) r.push(x.data() + i, std::min(chunk, x.size() - i), out);
        r.finish(out);
        EXPECT_EQ(out, whole) << "chunk " << chunk;
    }
}

TEST(Resampler, RejectsRatesOutsideRange) {
    EXPECT_THROW(mp::audio::Resampler(7999.0), std::invalid_argument);
    EXPECT_THROW(mp::audio::Resampler(192000.0), std::invalid_argument);
    EXPECT_THROW(mp::audio::Resampler(NAN), std::invalid_argument);
}

}  // namespace

#include "audio/mfcc.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <complex>
#include <stdexcept>

#include <kissfft.hh>

#include "audio/mel_bank.hpp"
#include "audio/meta_number.hpp"
#include "audio/pcm.hpp"
#include "audio/resampler.hpp"
#include "audio/sliding_buffer.hpp"
#include "io/checked.hpp"

namespace mp::audio {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr size_t kInputBlock = 2048;  // input samples resampled per step

int samplesOf(double ms, double rate) { return static_cast<int>(std::llround(ms * 0.001 * rate)); }

void require(bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("MfccConfig: " + what);
}

std::vector<float> makeWindow(Window type, int n) {
    std::vector<float> w(n);
    const double a = 2.0 * kPi / (n - 1);
    for (int i = 0; i < n; ++i) {
        const double hann = 0.5 - 0.5 * std::cos(a * i);
        switch (type) {
            case Window::Povey: w[i] = static_cast<float>(std::pow(hann, 0.85)); break;
            case Window::Hamming: w[i] = static_cast<float>(0.54 - 0.46 * std::cos(a * i)); break;
            case Window::Hann: w[i] = static_cast<float>(hann); break;
        }
    }
    return w;
}

// Kaldi's delta filters: scales[0] = [1]; each order convolves the previous
// with the regression window j / sum(j^2), j = -W..W.
std::vector<std::vector<float>> deltaScales(int order, int window) {
    std::vector<std::vector<float>> scales{{1.0f}};
    double normalizer = 0.0;
    for (int j = -window; j <= window; ++j) normalizer += j * j;
    for (int i = 1; i <= order; ++i) {
        const auto& prev = scales.back();
        const int prevOffset = (static_cast<int>(prev.size()) - 1) / 2;
        std::vector<float> cur(prev.size() + 2 * window, 0.0f);
        for (int j = -window; j <= window; ++j)
            for (int k = -prevOffset; k <= prevOffset; ++k)
                cur[j + k + prevOffset + window] += static_cast<float>(j * prev[k + prevOffset] / normalizer);
        scales.push_back(std::move(cur));
    }
    return scales;
}

// One analysis frame -> power spectrum and log energy. Owns every buffer it uses.
class FrameAnalyzer {
public:
    explicit FrameAnalyzer(const MfccConfig& c)
        : cfg_(c),
          length_(samplesOf(c.frameLengthMs, c.sampleRate)),
          padded_(c.roundToPowerOfTwo ? paddedLength(length_) : length_ + (length_ & 1)),
          fft_(static_cast<size_t>(padded_ / 2), false),
          window_(makeWindow(c.window, length_)),
          frame_(padded_, 0.0f),
          spectrum_(padded_ / 2),
          power_(padded_ / 2) {}

    int length() const { return length_; }
    int fftSize() const { return padded_; }
    // The last frame's power spectrum, fftSize()/2 bins below Nyquist.
    const float* power() const { return power_.data(); }

    // Computes power() of the frame at `samples`; returns its log energy.
    float analyze(const float* samples) {
        float* x = frame_.data();
        for (int i = 0; i < length_; ++i) x[i] = samples[i] * cfg_.inputScale;
        if (cfg_.removeDcOffset) {
            float mean = 0.0f;
            for (int i = 0; i < length_; ++i) mean += x[i];
            mean /= static_cast<float>(length_);
            for (int i = 0; i < length_; ++i) x[i] -= mean;
        }
        float energy = cfg_.rawEnergy ? sumSquares(x) : 0.0f;
        if (cfg_.preemphasis != 0.0) {
            const float p = static_cast<float>(cfg_.preemphasis);
            for (int i = length_ - 1; i > 0; --i) x[i] -= p * x[i - 1];
            x[0] -= p * x[0];
        }
        for (int i = 0; i < length_; ++i) x[i] *= window_[i];
        std::fill(x + length_, x + padded_, 0.0f);
        if (!cfg_.rawEnergy) energy = sumSquares(x);

        fft_.transform_real(x, spectrum_.data());
        power_[0] = spectrum_[0].real() * spectrum_[0].real();  // the Nyquist bin (imag) is unused
        for (int k = 1; k < padded_ / 2; ++k) power_[k] = std::norm(spectrum_[k]);
        float logEnergy = std::log(std::max(energy, FLT_EPSILON));
        if (cfg_.energyFloor > 0.0) logEnergy = std::max(logEnergy, static_cast<float>(std::log(cfg_.energyFloor)));
        return logEnergy;
    }

private:
    static int paddedLength(int n) {
        int p = 1;
        while (p < n) p *= 2;
        return p;
    }

    float sumSquares(const float* x) const {
        float s = 0.0f;
        for (int i = 0; i < length_; ++i) s += x[i] * x[i];
        return s;
    }

    const MfccConfig cfg_;
    const int length_, padded_;
    kissfft<float> fft_;
    std::vector<float> window_, frame_;
    std::vector<std::complex<float>> spectrum_;
    std::vector<float> power_;
};

}  // namespace

// ---- MfccConfig --------------------------------------------------------------

const char* windowName(Window w) {
    switch (w) {
        case Window::Povey: return "povey";
        case Window::Hamming: return "hamming";
        case Window::Hann: return "hann";
    }
    return "?";
}

Window windowFromName(const std::string& name) {
    for (Window w : {Window::Povey, Window::Hamming, Window::Hann})
        if (name == windowName(w)) return w;
    throw std::invalid_argument("unknown window '" + name + "' (expected povey, hamming or hann)");
}

const char* featureOutputName(FeatureOutput o) { return o == FeatureOutput::Mfcc ? "mfcc" : "log_mel"; }

FeatureOutput featureOutputFromName(const std::string& name) {
    for (FeatureOutput o : {FeatureOutput::Mfcc, FeatureOutput::LogMel})
        if (name == featureOutputName(o)) return o;
    throw std::invalid_argument("unknown feature output '" + name + "' (expected mfcc or log_mel)");
}

MfccConfig MfccConfig::kaldi() { return MfccConfig{}; }

MfccConfig MfccConfig::model() {
    MfccConfig c;
    c.blockMs = 40.0;
    c.frameShiftMs = 7.5;  // three 25 ms frames fill a 40 ms block exactly
    c.highFreq = 7000.0;
    return c;
}

MfccConfig MfccConfig::fbank() {
    MfccConfig c;
    c.output = FeatureOutput::LogMel;
    c.numMelBins = 40;
    c.highFreq = 7000.0;
    c.useEnergy = false;
    return c;
}

MfccConfig MfccConfig::preset(const std::string& name) {
    if (name == "kaldi") return kaldi();
    if (name == "model") return model();
    if (name == "fbank") return fbank();
    throw std::invalid_argument("unknown MFCC preset '" + name + "' (expected kaldi, model or fbank)");
}

double MfccConfig::vectorPeriodSeconds() const { return (blockMs > 0.0 ? blockMs : frameShiftMs) * 0.001; }

double MfccConfig::resolvedHighFreq() const { return highFreq > 0.0 ? highFreq : 0.5 * sampleRate + highFreq; }

void MfccConfig::validate() const {
    validateSampleRate(sampleRate, "MfccConfig sampleRate");
    // Upper bounds first: every length below is then a small int.
    const std::string maxMs = std::to_string(int(kMaxFrameMs));
    require(frameLengthMs <= kMaxFrameMs, "frameLengthMs must be at most " + maxMs);
    require(frameShiftMs <= kMaxFrameMs, "frameShiftMs must be at most " + maxMs);
    require(blockMs >= 0.0 && blockMs <= kMaxFrameMs, "blockMs must be in 0.." + maxMs);
    require(frameLengthMs > 0.0 && samplesOf(frameLengthMs, sampleRate) >= 2, "frameLengthMs too small");
    require(frameShiftMs > 0.0 && samplesOf(frameShiftMs, sampleRate) >= 1, "frameShiftMs too small");
    require(blockMs == 0.0 || samplesOf(blockMs, sampleRate) >= samplesOf(frameLengthMs, sampleRate),
            "blockMs must be 0 or at least frameLengthMs");
    require(std::isfinite(inputScale) && inputScale > 0.0f, "inputScale must be positive");
    require(preemphasis >= 0.0 && preemphasis < 1.0, "preemphasis must be in [0, 1)");
    require(numMelBins >= 3 && numMelBins <= kMaxMelBins, "numMelBins must be in 3.." + std::to_string(kMaxMelBins));
    require(std::isfinite(lowFreq) && std::isfinite(highFreq) && lowFreq >= 0.0 && lowFreq < resolvedHighFreq() &&
                resolvedHighFreq() <= 0.5 * sampleRate,
            "mel range lowFreq..highFreq must satisfy 0 <= low < high <= Nyquist");
    require(std::isfinite(vtlnLow) && std::isfinite(vtlnHigh) && lowFreq < vtlnLow && vtlnLow < vtlnHigh &&
                vtlnHigh < resolvedHighFreq(),
            "vtlnLow and vtlnHigh must satisfy lowFreq < vtlnLow < vtlnHigh < highFreq");
    validateWarp(vtlnWarp);
    if (output == FeatureOutput::Mfcc) {
        require(numCeps >= 1 && numCeps <= numMelBins, "numCeps must be in 1..numMelBins");
        require(cepstralLifter >= 0.0, "cepstralLifter must be >= 0");
    }
    require(energyFloor >= 0.0, "energyFloor must be >= 0");
    require(deltaOrder >= 0 && deltaOrder <= 2, "deltaOrder must be 0, 1 or 2");
    require(deltaWindow >= 1 && deltaWindow <= kMaxDeltaWindow,
            "deltaWindow must be in 1.." + std::to_string(kMaxDeltaWindow));
    require(std::isfinite(lowFreq) && std::isfinite(highFreq) && std::isfinite(cepstralLifter) &&
                std::isfinite(energyFloor) && std::isfinite(preemphasis),
            "lowFreq, highFreq, cepstralLifter, energyFloor and preemphasis must be finite");
}

// Kaldi asserts the same: the inflection points l < h stay inside the mel range.
void MfccConfig::validateWarp(double warp) const {
    require(warp >= 0.5 && warp <= 2.0, "VTLN warp " + exactNumberText(warp) + " is outside [0.5, 2]");
    require(vtlnLow * std::max(1.0, warp) < vtlnHigh * std::min(1.0, warp),
            "VTLN warp " + exactNumberText(warp) + " puts vtlnLow * max(1, warp) above vtlnHigh * min(1, warp)");
}

void MfccConfig::save(io::Container& c, const std::string& prefix) const {
    const auto put = [&](const char* key, double v) { c.setMeta(prefix + "/" + key, exactNumberText(v)); };
    c.setMeta(prefix + "/output", featureOutputName(output));
    put("sample_rate", sampleRate);
    put("frame_length_ms", frameLengthMs);
    put("frame_shift_ms", frameShiftMs);
    put("block_ms", blockMs);
    put("input_scale", inputScale);
    put("remove_dc_offset", removeDcOffset);
    put("preemphasis", preemphasis);
    c.setMeta(prefix + "/window", windowName(window));
    put("round_to_power_of_two", roundToPowerOfTwo);
    put("num_mel_bins", numMelBins);
    put("low_freq", lowFreq);
    put("high_freq", highFreq);
    put("vtln_warp", vtlnWarp);
    put("vtln_low", vtlnLow);
    put("vtln_high", vtlnHigh);
    put("num_ceps", numCeps);
    put("cepstral_lifter", cepstralLifter);
    put("use_energy", useEnergy);
    put("raw_energy", rawEnergy);
    put("energy_floor", energyFloor);
    put("delta_order", deltaOrder);
    put("delta_window", deltaWindow);
}

MfccConfig MfccConfig::load(const io::Container& c, const std::string& prefix) {
    // Ranges first (a file value never reaches an int cast unchecked), then
    // validate() for the relations between fields.
    const io::Fields f(c, prefix + "/");
    MfccConfig m;
    // Older files have no VTLN fields: the defaults (no warp) then.
    const auto optional = [&](const char* key, double lo, double hi, double fallback) {
        return f.hasMeta(key) ? f.real(key, lo, hi) : fallback;
    };
    m.sampleRate = f.real("sample_rate", kMinSampleRate, kMaxSampleRate);
    m.frameLengthMs = f.real("frame_length_ms", 0.0, kMaxFrameMs);
    m.frameShiftMs = f.real("frame_shift_ms", 0.0, kMaxFrameMs);
    m.blockMs = f.real("block_ms", 0.0, kMaxFrameMs);
    m.inputScale = static_cast<float>(f.real("input_scale", 0.0, 1e9));
    m.removeDcOffset = f.flag("remove_dc_offset");
    m.preemphasis = f.real("preemphasis", 0.0, 1.0);
    m.window = windowFromName(f.text("window"));
    m.roundToPowerOfTwo = f.flag("round_to_power_of_two");
    m.numMelBins = static_cast<int>(f.integer("num_mel_bins", 3, kMaxMelBins));
    m.lowFreq = f.real("low_freq", 0.0, kMaxSampleRate);
    m.highFreq = f.real("high_freq", -kMaxSampleRate, kMaxSampleRate);
    m.vtlnWarp = optional("vtln_warp", 0.5, 2.0, m.vtlnWarp);
    m.vtlnLow = optional("vtln_low", 0.0, kMaxSampleRate, m.vtlnLow);
    m.vtlnHigh = optional("vtln_high", 0.0, kMaxSampleRate, m.vtlnHigh);
    m.numCeps = static_cast<int>(f.integer("num_ceps", 1, kMaxMelBins));
    m.cepstralLifter = f.real("cepstral_lifter", 0.0, 1e6);
    m.useEnergy = f.flag("use_energy");
    m.rawEnergy = f.flag("raw_energy");
    m.energyFloor = f.real("energy_floor", 0.0, 1e30);
    m.deltaOrder = static_cast<int>(f.integer("delta_order", 0, 2));
    m.deltaWindow = static_cast<int>(f.integer("delta_window", 1, kMaxDeltaWindow));
    try {
        if (f.hasMeta("output")) m.output = featureOutputFromName(f.text("output"));
        m.validate();
    } catch (const std::invalid_argument& e) {
        throw io::FormatError(prefix + ": " + e.what());
    }
    return m;
}

// ---- MfccExtractor -----------------------------------------------------------

struct MfccExtractor::Impl {
    Impl(const MfccConfig& c, double inputRate, const std::vector<double>& warps)
        : cfg(c),
          resampler(inputRate, c.sampleRate),
          analyzer(c),
          banks(makeBanks(c, analyzer.fftSize(), warps)),
          numWarps(static_cast<int>(warps.size())),
          staticDim(c.staticDim()),
          shift(samplesOf(c.frameShiftMs, c.sampleRate)),
          framesPerGroup(c.blockMs > 0.0 ? 1 + (samplesOf(c.blockMs, c.sampleRate) - analyzer.length()) / shift : 1),
          groupStride(c.blockMs > 0.0 ? samplesOf(c.blockMs, c.sampleRate) : shift),
          samples(static_cast<size_t>(groupStride + analyzer.length()) + resampler.maxOutputFor(kInputBlock), 0),
          logMel(static_cast<size_t>(numWarps) * c.numMelBins),
          melSum(logMel.size()),
          scales(deltaScales(c.deltaOrder, c.deltaWindow)),
          maxOffset((static_cast<int>(scales.back().size()) - 1) / 2),
          ring(static_cast<size_t>(2 * maxOffset + 1) * numWarps * staticDim),
          vec(static_cast<size_t>(numWarps) * c.dim()) {
        resampled.reserve(resampler.maxOutputFor(kInputBlock));
        if (c.output == FeatureOutput::Mfcc) {
            // Orthonormal DCT-II rows (Kaldi's ComputeDctMatrix), liftering folded in.
            dct.resize(static_cast<size_t>(c.numCeps) * c.numMelBins);
            const double n = c.numMelBins;
            for (int k = 0; k < c.numCeps; ++k) {
                const double lifter =
                    c.cepstralLifter > 0.0 ? 1.0 + 0.5 * c.cepstralLifter * std::sin(kPi * k / c.cepstralLifter) : 1.0;
                for (int j = 0; j < c.numMelBins; ++j) {
                    const double basis =
                        k == 0 ? std::sqrt(1.0 / n) : std::sqrt(2.0 / n) * std::cos(kPi / n * (j + 0.5) * k);
                    dct[static_cast<size_t>(k) * c.numMelBins + j] = static_cast<float>(basis * lifter);
                }
            }
        }
    }

    static std::vector<MelBank> makeBanks(const MfccConfig& c, int fftSize, const std::vector<double>& warps) {
        if (warps.empty()) throw std::invalid_argument("MfccExtractor: no warp factors given");
        std::vector<MelBank> b;
        b.reserve(warps.size());
        for (double w : warps) b.emplace_back(c, fftSize, w);
        return b;
    }

    int64_t frameStart(int64_t f) const { return (f / framesPerGroup) * groupStride + (f % framesPerGroup) * shift; }

    // Analyses every analysis frame now complete in `samples`: one power
    // spectrum, then every warp's mel bank.
    void analyzeReady(std::vector<float>& out) {
        const int bins = cfg.numMelBins;
        while (frameStart(framesDone) + analyzer.length() <= samples.end()) {
            const float logEnergy = analyzer.analyze(samples.at(frameStart(framesDone)));
            for (int w = 0; w < numWarps; ++w) banks[w].logEnergies(analyzer.power(), &logMel[static_cast<size_t>(w) * bins]);
            if (framesDone % framesPerGroup == 0) {
                std::fill(melSum.begin(), melSum.end(), 0.0f);
                energySum = 0.0f;
            }
            for (size_t b = 0; b < melSum.size(); ++b) melSum[b] += logMel[b];
            energySum += logEnergy;
            ++framesDone;
            if (framesDone % framesPerGroup == 0) addStatic(out);
        }
        samples.discardBefore(frameStart(framesDone));
    }

    // Averaged log-mel of one group -> each warp's static vector (cepstra or
    // log-mel), stored in the delta ring.
    void addStatic(std::vector<float>& out) {
        const float inv = 1.0f / static_cast<float>(framesPerGroup);
        const int bins = cfg.numMelBins;
        float* slot = &ring[static_cast<size_t>(staticCount % (2 * maxOffset + 1)) * numWarps * staticDim];
        for (int w = 0; w < numWarps; ++w) {
            const float* mel = &melSum[static_cast<size_t>(w) * bins];
            float* c = slot + static_cast<size_t>(w) * staticDim;
            if (cfg.output == FeatureOutput::Mfcc) {
                for (int k = 0; k < cfg.numCeps; ++k) {
                    const float* row = &dct[static_cast<size_t>(k) * bins];
                    float s = 0.0f;
                    for (int b = 0; b < bins; ++b) s += row[b] * (mel[b] * inv);
                    c[k] = s;
                }
                if (cfg.useEnergy) c[0] = energySum * inv;
            } else {
                if (cfg.useEnergy) *c++ = energySum * inv;
                for (int b = 0; b < bins; ++b) c[b] = mel[b] * inv;
            }
        }
        ++staticCount;
        if (staticCount > maxOffset) emit(staticCount - 1 - maxOffset, INT64_MAX, out);
    }

    // Output frame t: for each warp, its static vector and their delta
    // filters over the ring, frame indices clamped to [0, last].
    void emit(int64_t t, int64_t last, std::vector<float>& out) {
        const int64_t ringSize = 2 * maxOffset + 1;
        const size_t frameStride = static_cast<size_t>(numWarps) * staticDim;
        for (int w = 0; w < numWarps; ++w) {
            for (size_t order = 0; order < scales.size(); ++order) {
                const auto& s = scales[order];
                const int off = (static_cast<int>(s.size()) - 1) / 2;
                float* dst = &vec[static_cast<size_t>(w) * cfg.dim() + order * staticDim];
                std::fill(dst, dst + staticDim, 0.0f);
                for (int j = -off; j <= off; ++j) {
                    const int64_t f = std::clamp<int64_t>(t + j, 0, last);
                    const float* src = &ring[static_cast<size_t>(f % ringSize) * frameStride + static_cast<size_t>(w) * staticDim];
                    for (int k = 0; k < staticDim; ++k) dst[k] += s[j + off] * src[k];
                }
            }
        }
        out.insert(out.end(), vec.begin(), vec.end());
        ++emitted;
    }

    void feedResampled(std::vector<float>& out) {
        const float* p = resampled.data();
        size_t n = resampled.size();
        while (n > 0) {
            const size_t took = samples.append(p, n);
            p += took;
            n -= took;
            analyzeReady(out);
        }
        resampled.clear();
    }

    MfccConfig cfg;
    Resampler resampler;
    FrameAnalyzer analyzer;
    std::vector<MelBank> banks;
    int numWarps, staticDim;
    int shift, framesPerGroup, groupStride;
    SlidingBuffer samples;
    std::vector<float> resampled, logMel, melSum;
    float energySum = 0.0f;
    std::vector<float> dct;
    std::vector<std::vector<float>> scales;
    int maxOffset;
    std::vector<float> ring, vec;
    int64_t framesDone = 0, staticCount = 0;
    size_t emitted = 0, pushed = 0;
    bool finished = false;
};

namespace {
const MfccConfig& validated(const MfccConfig& c) {
    c.validate();
    return c;
}
}  // namespace

MfccExtractor::MfccExtractor(const MfccConfig& config, double inputRate)
    : MfccExtractor(config, inputRate, {config.vtlnWarp}) {}
MfccExtractor::MfccExtractor(const MfccConfig& config, double inputRate, const std::vector<double>& warps)
    : impl_(std::make_unique<Impl>(validated(config), inputRate, warps)) {}
MfccExtractor::~MfccExtractor() = default;
MfccExtractor::MfccExtractor(MfccExtractor&&) noexcept = default;
MfccExtractor& MfccExtractor::operator=(MfccExtractor&&) noexcept = default;

void MfccExtractor::push(const float* pcm, size_t n, std::vector<float>& out) {
    Impl& m = *impl_;
    if (m.finished) throw std::logic_error("MfccExtractor::push after finish()");
    validateFinite(pcm, n, m.pushed);
    m.pushed += n;
    for (size_t done = 0; done < n; done += kInputBlock) {
        m.resampler.push(pcm + done, std::min(kInputBlock, n - done), m.resampled);
        m.feedResampled(out);
    }
}

void MfccExtractor::finish(std::vector<float>& out) {
    Impl& m = *impl_;
    if (m.finished) return;
    m.finished = true;
    m.resampler.finish(m.resampled);
    m.feedResampled(out);
    for (int64_t t = static_cast<int64_t>(m.emitted); t < m.staticCount; ++t) m.emit(t, m.staticCount - 1, out);
}

int MfccExtractor::dim() const { return impl_->cfg.dim(); }
int MfccExtractor::numWarps() const { return impl_->numWarps; }
size_t MfccExtractor::framesEmitted() const { return impl_->emitted; }
const MfccConfig& MfccExtractor::config() const { return impl_->cfg; }

Eigen::MatrixXf computeMfcc(const float* pcm, size_t n, double inputRate, const MfccConfig& config) {
    return computeMfccAtWarps(pcm, n, inputRate, config, {config.vtlnWarp}).front();
}

std::vector<Eigen::MatrixXf> computeMfccAtWarps(const float* pcm, size_t n, double inputRate,
                                                const MfccConfig& config, const std::vector<double>& warps) {
    MfccExtractor ex(config, inputRate, warps);
    std::vector<float> out;
    ex.push(pcm, n, out);
    ex.finish(out);
    const Eigen::Index frames = static_cast<Eigen::Index>(ex.framesEmitted()), d = ex.dim(), k = ex.numWarps();
    const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> all(out.data(), frames, k * d);
    std::vector<Eigen::MatrixXf> perWarp;
    for (Eigen::Index w = 0; w < k; ++w) perWarp.emplace_back(all.middleCols(w * d, d));
    return perWarp;
}

}  // namespace mp::audio

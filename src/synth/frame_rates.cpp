#include "synth/frame_rates.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mp::synth {

FrameRates FrameRates::of(const audio::MfccConfig& f, double videoFps) {
    FrameRates r;
    const double hopsPerVideoFrame = 1.0 / videoFps / f.vectorPeriodSeconds();
    r.perVideoFrame = static_cast<int>(std::lround(hopsPerVideoFrame));
    if (r.perVideoFrame < 1 || std::abs(hopsPerVideoFrame - r.perVideoFrame) > 1e-9)
        throw std::invalid_argument("the front end's frame rate is not a whole multiple of the video's");
    // Block-averaged presets describe their block; per-frame ones are centred half a window in.
    r.centre = f.blockMs > 0 ? 0.5 : 0.5 * f.frameLengthMs / f.frameShiftMs;
    r.validate();
    return r;
}

void FrameRates::validate() const {
    if (perVideoFrame < 1 || perVideoFrame > 64) throw std::invalid_argument("FrameRates: perVideoFrame must be in [1, 64]");
    if (!(centre >= 0 && centre < 64)) throw std::invalid_argument("FrameRates: centre must be in [0, 64)");
}

double FrameRates::videoPosition(long n) const { return (double(n) + centre) / perVideoFrame - 0.5; }

long FrameRates::encoderFrame(long t) const { return std::max(0L, std::lround((double(t) + 0.5) * perVideoFrame - centre)); }

long FrameRates::videoFrames(long encoderFrames) const {
    long t = 0;  // encoderFrame(t) increases with t
    while (encoderFrame(t) < encoderFrames) ++t;
    return t;
}

Eigen::MatrixXd visualAtEncoderFrames(const Eigen::MatrixXd& visual, long encoderFrames, const FrameRates& rates) {
    if (visual.rows() == 0) throw std::invalid_argument("visualAtEncoderFrames: no video frames");
    const double last = double(visual.rows() - 1);
    Eigen::MatrixXd out(encoderFrames, visual.cols());
    for (long n = 0; n < encoderFrames; ++n) {
        const double v = std::clamp(rates.videoPosition(n), 0.0, last);
        const Eigen::Index i = Eigen::Index(std::floor(v));
        const double w = v - double(i);
        out.row(n) = w == 0 ? visual.row(i) : Eigen::RowVectorXd((1 - w) * visual.row(i) + w * visual.row(i + 1));
        if (!out.row(n).allFinite()) out.row(n).setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    return out;
}

Eigen::MatrixXf videoRateFeatures(const Eigen::MatrixXf& frames, const FrameRates& rates) {
    const Eigen::Index T = rates.videoFrames(frames.rows()), r = rates.perVideoFrame;
    Eigen::MatrixXf out(T, frames.cols());
    for (Eigen::Index t = 0; t < T; ++t) {
        // A long analysis window (a centre of many hops) counts video frames
        // whose block starts past the last encoder frame: they get the last one.
        const Eigen::Index from = std::min<Eigen::Index>(r * t, frames.rows() - 1);
        const Eigen::Index n = std::min<Eigen::Index>(r, frames.rows() - from);
        out.row(t) = frames.middleRows(from, n).colwise().mean();
    }
    return out;
}

Eigen::MatrixXf packPerVideoFrame(const Eigen::MatrixXf& frames, const FrameRates& rates, Eigen::Index videoFrames) {
    if (frames.rows() < 1) throw std::invalid_argument("packPerVideoFrame: no encoder frames");
    const Eigen::Index r = rates.perVideoFrame, d = frames.cols();
    Eigen::MatrixXf out(videoFrames, r * d);
    for (Eigen::Index t = 0; t < videoFrames; ++t)
        for (Eigen::Index k = 0; k < r; ++k)
            out.block(t, k * d, 1, d) = frames.row(std::min(r * t + k, frames.rows() - 1));
    return out;
}

Eigen::MatrixXf unpackPerVideoFrame(const Eigen::MatrixXf& packed, const FrameRates& rates) {
    const Eigen::Index r = rates.perVideoFrame;
    if (packed.cols() % r != 0)
        throw std::invalid_argument("unpackPerVideoFrame: " + std::to_string(packed.cols()) +
                                    " columns are not " + std::to_string(r) + " frames side by side");
    const Eigen::Index d = packed.cols() / r;
    Eigen::MatrixXf out(r * packed.rows(), d);
    for (Eigen::Index t = 0; t < packed.rows(); ++t)
        for (Eigen::Index k = 0; k < r; ++k) out.row(r * t + k) = packed.block(t, k * d, 1, d);
    return out;
}

}  // namespace mp::synth

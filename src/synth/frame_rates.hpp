#pragma once
// How the encoder's frames (one every hop, a 10 ms hop with 25 ms windows
// for the fbank front end) line up with the video frames of the training
// targets (25 Hz). Encoder frame n is centred `centre + n` hops from the
// start (half a window); video frame t at (t + 0.5) r hops, r = hops per
// video frame. Video frame t is represented by the encoder frame nearest its
// centre, round((t + 0.5) r - centre): 4t + 1 at 10 ms, centred 2.5 ms after
// it. Training targets of encoder frame n are the video frames' parameters
// linearly interpolated at its centre.
#include <Eigen/Core>

#include "audio/mfcc.hpp"

namespace mp::synth {

struct FrameRates {
    int perVideoFrame = 1;  // r
    double centre = 0.5;    // of encoder frame 0, in hops

    static FrameRates of(const audio::MfccConfig& frontEnd, double videoFps);
    void validate() const;  // std::invalid_argument

    double videoPosition(long encoderFrame) const;  // in video frames (t at video frame t's centre)
    long encoderFrame(long videoFrame) const;       // the one nearest its centre
    long videoFrames(long encoderFrames) const;     // video frames whose encoder frame is among them
};

// Rows of `visual` (video frames) at encoder frame n's centre, linearly
// interpolated and clamped to the clip; a row is NaN where an interpolated
// neighbour is not finite.
Eigen::MatrixXd visualAtEncoderFrames(const Eigen::MatrixXd& visual, long encoderFrames, const FrameRates& rates);

// Video-rate audio features for the SGPLVM's audio GP: row t (of
// rates.videoFrames(frames.rows())) is the mean of encoder frames
// r t .. r t + r - 1 that exist.
Eigen::MatrixXf videoRateFeatures(const Eigen::MatrixXf& frames, const FrameRates& rates);

// Encoder frames packed one row per video frame: row t of the [videoFrames,
// r * dim] result holds encoder frames r t .. r t + r - 1 side by side (the
// last frame repeated where the audio ends early, frames past the video
// dropped), so that methods comparing at the video rate see every frame.
Eigen::MatrixXf packPerVideoFrame(const Eigen::MatrixXf& frames, const FrameRates& rates, Eigen::Index videoFrames);
// The inverse: [T, r * dim] -> [r T, dim].
Eigen::MatrixXf unpackPerVideoFrame(const Eigen::MatrixXf& packed, const FrameRates& rates);

}  // namespace mp::synth

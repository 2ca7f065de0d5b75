// How encoder frames (10 ms) line up with the video frames (25 Hz) of the training targets.
#include <gtest/gtest.h>

#include <cmath>

#include "audio/mfcc.hpp"
#include "synth/frame_rates.hpp"

TEST(SynthFrameRates, VideoFramesMapToEncoderFrames) {
    const mp::synth::FrameRates one, four{4, 1.25};
    for (long t = 0; t < 80; ++t) {
        EXPECT_EQ(one.encoderFrame(t), t);
        EXPECT_DOUBLE_EQ(one.videoPosition(t), double(t));
        // 10 ms hop, 25 ms windows: frame 4t + 1 is centred at 40t + 22.5 ms, video frame t at 40t + 20.
        EXPECT_EQ(four.encoderFrame(t), 4 * t + 1);
        EXPECT_DOUBLE_EQ(four.videoPosition(4 * t + 1), double(t) + 2.5 / 40);
    }
    EXPECT_EQ(one.videoFrames(75), 75);
    EXPECT_EQ(four.videoFrames(298), 75);  // 3 s of audio: floor((3000 - 25) / 10) + 1 frames
    EXPECT_EQ(four.videoFrames(301), 75);
    EXPECT_EQ(four.videoFrames(302), 76);
    Eigen::MatrixXd visual(4, 1);
    visual << 0, 10, 20, 30;
    const Eigen::MatrixXd z = mp::synth::visualAtEncoderFrames(visual, 16, four);
    EXPECT_DOUBLE_EQ(z(0, 0), 0);       // before video frame 0's centre: clamped
    EXPECT_DOUBLE_EQ(z(3, 0), 5.625);   // (3 + 1.25) / 4 - 0.5 = 0.5625 video frames
    EXPECT_DOUBLE_EQ(z(5, 0), 10.625);
    EXPECT_DOUBLE_EQ(z(15, 0), 30);     // after the last: clamped
    visual(2, 0) = std::nan("");
    const Eigen::MatrixXd holes = mp::synth::visualAtEncoderFrames(visual, 16, four);
    EXPECT_TRUE(std::isfinite(holes(5, 0)) == false && std::isfinite(holes(3, 0)));
}


TEST(SynthFrameRates, OfTheFrontEndAndVideoRateFeatures) {
    const mp::synth::FrameRates r = mp::synth::FrameRates::of(mp::audio::MfccConfig::fbank(), 25.0);
    EXPECT_EQ(r.perVideoFrame, 4);
    EXPECT_DOUBLE_EQ(r.centre, 1.25);  // half of a 25 ms window, in 10 ms hops
    Eigen::MatrixXf frames(10, 2);
    for (int n = 0; n < 10; ++n) frames.row(n) << float(n), float(2 * n);
    const Eigen::MatrixXf y = mp::synth::videoRateFeatures(frames, r);
    ASSERT_EQ(y.rows(), r.videoFrames(10));
    EXPECT_FLOAT_EQ(y(0, 0), 1.5f);  // mean of frames 0-3
    EXPECT_FLOAT_EQ(y(1, 1), 11.0f); // mean of 8, 10, 12, 14
    EXPECT_THROW(mp::synth::FrameRates::of(mp::audio::MfccConfig::fbank(), 30.0), std::invalid_argument);
}

// A 255 ms window (a model file may say so): its centre is 12.75 hops in, so
// more video frames are counted than blocks of four encoder frames fill (found
// by the fuzzer: the last blocks were read past the features' end).
TEST(SynthFrameRates, VideoRateFeaturesOfALongWindowStayInsideTheFrames) {
    mp::audio::MfccConfig wide = mp::audio::MfccConfig::fbank();
    wide.frameLengthMs = 255;
    const mp::synth::FrameRates r = mp::synth::FrameRates::of(wide, 25.0);
    EXPECT_DOUBLE_EQ(r.centre, 12.75);
    Eigen::MatrixXf frames(10, 1);
    for (int n = 0; n < 10; ++n) frames(n, 0) = float(n);
    ASSERT_GT(r.perVideoFrame * r.videoFrames(10), 10 + r.perVideoFrame);  // blocks past the end
    const Eigen::MatrixXf y = mp::synth::videoRateFeatures(frames, r);
    ASSERT_EQ(y.rows(), r.videoFrames(10));
    EXPECT_FLOAT_EQ(y(0, 0), 1.5f);
    EXPECT_FLOAT_EQ(y(2, 0), 8.5f);                 // the last frames' partial block
    EXPECT_FLOAT_EQ(y(y.rows() - 1, 0), 9.0f);      // past the end: the last frame
}

TEST(SynthFrameRates, PackedPerVideoFrameAndBack) {
    const mp::synth::FrameRates r{4, 1.25};
    Eigen::MatrixXf frames(10, 2);
    for (int n = 0; n < 10; ++n) frames.row(n) << float(n), float(-n);
    const Eigen::MatrixXf packed = mp::synth::packPerVideoFrame(frames, r, 3);
    ASSERT_EQ(packed.rows(), 3);
    ASSERT_EQ(packed.cols(), 8);
    EXPECT_FLOAT_EQ(packed(1, 0), 4.0f);   // row 1 starts at encoder frame 4
    EXPECT_FLOAT_EQ(packed(1, 7), -7.0f);  // and ends with frame 7's second value
    EXPECT_FLOAT_EQ(packed(2, 6), 9.0f);   // frame 11 does not exist: the last (9) repeated
    const Eigen::MatrixXf back = mp::synth::unpackPerVideoFrame(packed, r);
    ASSERT_EQ(back.rows(), 12);
    EXPECT_TRUE(back.topRows(10).isApprox(frames));
    EXPECT_THROW(mp::synth::unpackPerVideoFrame(Eigen::MatrixXf(2, 7), r), std::invalid_argument);
}

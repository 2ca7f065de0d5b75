#pragma once
// The comparison's sequences have one row per video frame (25 Hz), their
// audio rows holding the r encoder frames (10 ms) of that video frame side by
// side (synth::packPerVideoFrame). These adapters let a method work at its
// own rate:
//   VideoRateMethod    the paper's 25 Hz methods (Voice Puppetry, ridge,
//                      kNN, ...): audio as the mean of each video frame's
//                      encoder frames, trained on the runs of at least
//                      minSegment frames with finite visual parameters;
//   EncoderRateMethod  methods at the encoder's rate (learn::NeuralRegressor
//                      with rates r): audio unpacked to r rows per video
//                      frame, whole sequences (non-finite visual rows are
//                      for the method to leave unscored).
#include <memory>

#include "eval/audio_to_visual.hpp"
#include "synth/frame_rates.hpp"

namespace mp::eval {

class VideoRateMethod : public AudioToVisual {
public:
    VideoRateMethod(std::unique_ptr<AudioToVisual> inner, synth::FrameRates rates, int minSegment);
    void train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) override;
    Eigen::MatrixXd predict(const Eigen::MatrixXd& audio) const override;
    std::string name() const override { return inner_->name(); }
    const AudioToVisual& inner() const { return *inner_; }

private:
    Eigen::MatrixXd videoRate(const Eigen::MatrixXd& packed) const;

    std::unique_ptr<AudioToVisual> inner_;
    synth::FrameRates rates_;
    int minSegment_;
};

class EncoderRateMethod : public AudioToVisual {
public:
    EncoderRateMethod(std::unique_ptr<AudioToVisual> inner, synth::FrameRates rates);
    void train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) override;
    Eigen::MatrixXd predict(const Eigen::MatrixXd& audio) const override;
    std::string name() const override { return inner_->name(); }
    const AudioToVisual& inner() const { return *inner_; }

private:
    std::unique_ptr<AudioToVisual> inner_;
    synth::FrameRates rates_;
};

}  // namespace mp::eval

#pragma once
// Two neural baselines of the evaluation (eval::AudioToVisual), trained with
// learn::train on standardised visual targets with early stopping on a
// validation part of the training sequences; they predict with the portable
// nn::Network, as the browser would.
//   mlp  window of past and future audio frames -> 2 x 256 ReLU -> visual
//   tcn  causal dilated TCN (5 residual blocks of 64 channels, kernel 3)
// Future context is at most 2 video frames (80 ms at 25 fps).
//
// Audio may come at r frames per video frame (synth/frame_rates.hpp: r = 1
// for aligned 25 Hz features, r = 4 for a 10 ms hop): training targets are
// the visual parameters interpolated at each audio frame's centre, and video
// frame t is predicted by the audio frame nearest its centre.
#include <string>

#include "eval/audio_to_visual.hpp"
#include "eval/features.hpp"
#include "learn/trainer.hpp"
#include "synth/frame_rates.hpp"

namespace mp::learn {

class NeuralRegressor : public eval::AudioToVisual {
public:
    enum class Architecture { Mlp, Tcn };
    struct Options {
        Architecture architecture = Architecture::Tcn;
        synth::FrameRates rates;
        int past = 3;    // audio frames of the MLP's window before the frame
        int future = 2;  // audio frames of look-ahead (at most 2 video frames)
        std::vector<int> hidden = {256, 256};       // MLP
        int channels = 64, blocks = 5, kernel = 3;  // TCN
        EncoderOptions encoder;  // dropout, weight decay, seed, threads
        TrainOptions training;
        double validationFraction = 0.2;  // of the training sequences, for early stopping
        uint64_t seed = 1;                // the validation split
        EpochCallback onEpoch;

        void validate() const;  // std::invalid_argument naming the field
    };

    explicit NeuralRegressor(Options options);
    // audio[i] is [T_i, A] at r frames per video frame, visual[i] [V_i, P];
    // V_i must be rates.videoFrames(T_i) (within one frame for r > 1).
    // Frames with non-finite visual parameters are not scored.
    void train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) override;
    // [T, A] -> [rates.videoFrames(T), P].
    Eigen::MatrixXd predict(const Eigen::MatrixXd& audio) const override;
    std::string name() const override { return options_.architecture == Architecture::Mlp ? "mlp" : "tcn"; }

    const nn::Network& network() const { return network_; }  // on standardised audio and visual
    const TrainResult& training() const { return result_; }

private:
    nn::Spec spec(int audioWidth, int visualWidth) const;

    Options options_;
    eval::Standardiser audioScale_;
    Eigen::RowVectorXd visualMean_, visualScale_;
    nn::Network network_;
    TrainResult result_;
    bool trained_ = false;
};

// The baselines' settings (chosen on GRID s1 training clips, see regressors.cpp).
NeuralRegressor::Options mlpOptions(const synth::FrameRates& rates = {}, uint64_t seed = 1);
NeuralRegressor::Options tcnOptions(const synth::FrameRates& rates = {}, uint64_t seed = 1);

}  // namespace mp::learn

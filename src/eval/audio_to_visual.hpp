#pragma once
// The one interface every speech-to-face method is evaluated through: train
// on paired sequences of audio features and visual features (one row per
// video frame, audio and visual rows aligned), then predict the visual
// features of new audio.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace mp::eval {

class AudioToVisual {
public:
    virtual ~AudioToVisual() = default;
    // audio[i] is [T_i, A], visual[i] is [T_i, V] for the same T_i.
    virtual void train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) = 0;
    // [T, A] -> [T, V]. Throws std::logic_error before train().
    virtual Eigen::MatrixXd predict(const Eigen::MatrixXd& audio) const = 0;
    virtual std::string name() const = 0;
};

// Checks what every train() needs: as many audio as visual sequences, at
// least one, equal frame counts per pair, consistent widths, finite values.
// Throws std::invalid_argument naming the method and the problem.
void requireTrainingPairs(const std::string& method, const std::vector<Eigen::MatrixXd>& audio,
                          const std::vector<Eigen::MatrixXd>& visual);

// Checks a predict() input against the audio width seen in training.
void requirePredictInput(const std::string& method, bool trained, Eigen::Index expectedColumns,
                         const Eigen::MatrixXd& audio);

}  // namespace mp::eval

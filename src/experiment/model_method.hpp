#pragma once
// A trained model file (train::trainModel: encoder, shared GP-LVM, AAM) as a
// method of the comparison, predicting with offline synthesis from the
// comparison's packed audio rows (eval/frame_rate_adapters.hpp). One trained
// model serves every variant: setVariant() switches SGPLVM A (encoder, then
// refinement at 25 Hz), B (Viterbi over latent states, then refinement) and
// BC (the encoder alone at its own rate, what live synthesis gives). It is
// trained by trainModel from the clips' audio, so train() refuses.
#include <string>

#include "eval/audio_to_visual.hpp"
#include "synth/synthesizer.hpp"

namespace mp::experiment {

class ModelMethod : public eval::AudioToVisual {
public:
    explicit ModelMethod(synth::Model model);

    void train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) override;
    // [video frames, r x front-end dim] -> [video frames, AAM parameters].
    Eigen::MatrixXd predict(const Eigen::MatrixXd& audio) const override;
    std::string name() const override { return name_; }

    void setVariant(std::string name, synth::LatentInit init, int refineIterations);
    const synth::Model& model() const { return model_; }

private:
    synth::Model model_;
    synth::SynthOptions options_;
    std::string name_ = "sgplvm-bc";
};

}  // namespace mp::experiment

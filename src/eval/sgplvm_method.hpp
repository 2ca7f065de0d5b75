#pragma once
// The shared GP-LVM (Deena & Galata) as a method of the comparison: trained
// on the given normalised audio and visual sequences exactly as a model file
// is (synth::modelFromSequences), predicting with offline synthesis from
// either initialisation of the paper. One training serves every variant:
// setVariant() switches SGPLVM A (back-constraint, then refinement), B
// (Viterbi over latent states, then refinement) and BC (the back-constraint
// alone, X* = g(Y*), what live synthesis with no look-ahead gives).
#include "eval/audio_to_visual.hpp"
#include "synth/synthesizer.hpp"
#include "synth/train.hpp"

namespace mp::eval {

class SgplvmMethod : public AudioToVisual {
public:
    struct Options {
        synth::TrainOptions training;  // SGPLVM configuration, Viterbi states
        synth::SynthOptions synthesis;  // initialisation, refinement iterations
        gp::IterationCallback onIteration;  // sees every training iteration (progress)
    };
    // The AAM goes into the model so predictions have landmarks too.
    SgplvmMethod(aam::AamModel aam, Options options);

    void train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) override;
    Eigen::MatrixXd predict(const Eigen::MatrixXd& audio) const override;
    // The current variant's name: "sgplvm-a" until setVariant() says otherwise.
    std::string name() const override { return name_; }

    void setVariant(std::string name, synth::LatentInit init, int refineIterations) {
        name_ = std::move(name);
        options_.synthesis.init = init;
        options_.synthesis.refineIterations = refineIterations;
    }
    bool trained() const { return trained_; }
    const synth::Model& model() const;  // throws std::logic_error before train()
    double trainingSeconds() const { return trainingSeconds_; }

private:
    Options options_;
    synth::Model model_;
    std::string name_ = "sgplvm-a";
    bool trained_ = false;
    double trainingSeconds_ = 0;
};

}  // namespace mp::eval

#include "experiment/model_method.hpp"

#include <stdexcept>

namespace mp::experiment {

ModelMethod::ModelMethod(synth::Model model) : model_(std::move(model)) {}

void ModelMethod::train(const std::vector<Eigen::MatrixXd>&, const std::vector<Eigen::MatrixXd>&) {
    throw std::logic_error(name_ + ": a model file is trained by train::trainModel from its clips' audio");
}

void ModelMethod::setVariant(std::string name, synth::LatentInit init, int refineIterations) {
    name_ = std::move(name);
    options_.init = init;
    options_.refineIterations = refineIterations;
}

Eigen::MatrixXd ModelMethod::predict(const Eigen::MatrixXd& audio) const {
    const synth::FrameRates rates = model_.frameRates();
    eval::requirePredictInput(name_, true, Eigen::Index(rates.perVideoFrame) * model_.front.dim(), audio);
    const synth::SynthResult r =
        synth::synthesizeFeatures(model_, synth::unpackPerVideoFrame(audio.cast<float>(), rates), options_);
    const Eigen::Index T = audio.rows();
    Eigen::MatrixXd out(T, r.params.cols());
    for (Eigen::Index t = 0; t < T; ++t) {
        // At the encoder's rate the frame nearest the video frame's centre; at 25 Hz (A, B) the frame itself.
        const Eigen::Index row = r.fps > synth::Model::kVideoFps ? rates.encoderFrame(t) : t;
        out.row(t) = r.params.row(std::min<Eigen::Index>(row, r.frames() - 1)).cast<double>();
    }
    return out;
}

}  // namespace mp::experiment

#include "eval/sgplvm_method.hpp"

#include <chrono>
#include <stdexcept>

namespace mp::eval {
namespace {

std::vector<Eigen::MatrixXf> toFloat(const std::vector<Eigen::MatrixXd>& seqs) {
    std::vector<Eigen::MatrixXf> out;
    out.reserve(seqs.size());
    for (const auto& s : seqs) out.push_back(s.cast<float>());
    return out;
}

}  // namespace

SgplvmMethod::SgplvmMethod(aam::AamModel aam, Options options) : options_(std::move(options)) {
    model_.aam = std::move(aam);
    options_.training.sgplvm.validate();
}

void SgplvmMethod::train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) {
    requireTrainingPairs(name(), audio, visual);
    const auto start = std::chrono::steady_clock::now();
    synth::Model m = synth::modelFromSequences(toFloat(audio), toFloat(visual), model_.aam, options_.training,
                                                    options_.onIteration);
    trainingSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    model_ = std::move(m);
    trained_ = true;
}

Eigen::MatrixXd SgplvmMethod::predict(const Eigen::MatrixXd& audio) const {
    requirePredictInput(name(), trained_, trained_ ? model_.sgplvm.audioDim() : 0, audio);
    return synth::synthesizeFeatures(model_, audio.cast<float>(), options_.synthesis).params.cast<double>();
}

const synth::Model& SgplvmMethod::model() const {
    if (!trained_) throw std::logic_error("sgplvm: model() before train()");
    return model_;
}

}  // namespace mp::eval

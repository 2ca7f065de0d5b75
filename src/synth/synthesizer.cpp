#include "synth/synthesizer.hpp"

#include <cmath>
#include <stdexcept>

namespace mp::synth {

LatentInit parseLatentInit(const std::string& name) {
    if (name == "bc") return LatentInit::BackConstraint;
    if (name == "hmm") return LatentInit::Hmm;
    throw std::invalid_argument("unknown initialisation '" + name + "' (expected bc or hmm)");
}

LatentDecoder::LatentDecoder(const Model& model)
    : model_(model), z_(model.sgplvm.visualDim()), speaker_(2 * size_t(model.landmarkCount())) {}

float LatentDecoder::decode(const gp::ConstRowRef& x, float* params, float* landmarks, AvatarFrame& avatar) {
    const double var = model_.sgplvm.predictVisual(x, z_, true);
    const Eigen::RowVectorXd& mean = model_.sgplvm.visualGp().offset;
    for (Eigen::Index i = 0; i < z_.size(); ++i)
        params[i] = static_cast<float>(mean[i] + model_.gain[i] * (z_[i] - mean[i]));
    model_.drawn().shapeFromParams(params, landmarks);
    // A model whose numbers are in range can still overflow for some audio:
    // an error, never a silent NaN frame.
    bool finite = std::isfinite(static_cast<float>(var));
    for (Eigen::Index i = 0; i < z_.size(); ++i) finite = finite && std::isfinite(params[i]);
    for (int i = 0; i < 2 * model_.landmarkCount(); ++i) finite = finite && std::isfinite(landmarks[i]);
    if (!finite)
        throw std::runtime_error("synthesis produced non-finite values: the model's numbers are out of range for this audio");
    if (model_.avatar) {
        const float* speaker = landmarks;
        if (model_.drawnFace) {
            model_.aam.shapeFromParams(params, speaker_.data());
            speaker = speaker_.data();
        }
        avatar = avatarFrame(*model_.avatar, speaker);
    }
    return static_cast<float>(var);
}

namespace {

SynthResult decodeAll(const Model& model, const gp::Mat& X, double fps) {
    const int T = static_cast<int>(X.rows());
    SynthResult r;
    r.fps = fps;
    r.latent = X.cast<float>();
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> params(T, model.paramCount()),
        landmarks(T, 2 * model.landmarkCount());
    r.variance.resize(T);
    LatentDecoder decoder(model);
    AvatarFrame avatar;
    for (int t = 0; t < T; ++t) {
        r.variance[t] = decoder.decode(X.row(t), params.row(t).data(), landmarks.row(t).data(), avatar);
        if (model.avatar) r.avatar.push_back(avatar);
    }
    r.params = params;
    r.landmarks = landmarks;
    return r;
}

}  // namespace

SynthResult synthesizeFeatures(const Model& model, const Eigen::MatrixXf& features, const SynthOptions& options) {
    if (features.rows() < 1) throw std::invalid_argument("audio too short: not one frame of features");
    if (features.cols() != model.front.dim())
        throw std::invalid_argument("features have " + std::to_string(features.cols()) + " coefficients, the model " +
                                    std::to_string(model.front.dim()));
    if (options.refineIterations < 0 || options.refineIterations > kMaxRefineIterations)
        throw std::invalid_argument("refinement iterations must be 0.." + std::to_string(kMaxRefineIterations) +
                                    ", got " + std::to_string(options.refineIterations));
    const nn::Frames latent = model.encoder.forward(features);
    if (options.init == LatentInit::BackConstraint && options.refineIterations == 0)
        return decodeAll(model, latent.cast<double>(), model.fps());

    // The paper's A and B at the video rate of the GPs' training targets.
    const FrameRates rates = model.frameRates();
    const gp::Mat Y = videoRateFeatures(features, rates).cast<double>();
    if (Y.rows() < 1) throw std::invalid_argument("audio too short: not one 40 ms video frame");
    gp::Mat X;
    if (options.init == LatentInit::BackConstraint) {
        X.resize(Y.rows(), model.sgplvm.latentDim());
        for (Eigen::Index t = 0; t < Y.rows(); ++t) X.row(t) = latent.row(rates.encoderFrame(t)).cast<double>();
    } else {
        X = model.sgplvm.viterbiInit(Y);
    }
    if (options.refineIterations > 0) {
        gp::LatentRefiner refiner(model.sgplvm, static_cast<int>(Y.rows()));
        refiner.refine(Y, X, options.refineIterations);
    }
    return decodeAll(model, X, Model::kVideoFps);
}

SynthResult synthesize(const Model& model, const float* pcm, size_t n, double sampleRate,
                       const SynthOptions& options) {
    return synthesizeFeatures(model, frontEndFeatures(model.front, pcm, n, sampleRate), options);
}

StreamingSynthesizer::StreamingSynthesizer(const Model& model, double sampleRate)
    : model_(model),
      frontEnd_(model.front, sampleRate),
      encoder_(model.encoder),
      decoder_(model),
      latentF_(model.encoder.outputs()),
      latent_(model.encoder.outputs()),
      params_(model.paramCount()),
      landmarks_(2 * model.landmarkCount()) {
    fresh_.reserve(64 * static_cast<size_t>(model.front.dim()));
}

StreamingSynthesizer::~StreamingSynthesizer() = default;

double StreamingSynthesizer::latencySeconds() const {
    const audio::MfccConfig& f = model_.front.fbank;
    return (model_.encoder.future() * f.frameShiftMs + f.frameLengthMs) / 1000.0;
}

void StreamingSynthesizer::push(const float* pcm, size_t n, const FrameCallback& onFrame) {
    if (ended_) throw std::logic_error("stream already finished");
    fresh_.clear();
    frontEnd_.push(pcm, n, fresh_);
    encodeFresh(onFrame, false);
}

void StreamingSynthesizer::finish(const FrameCallback& onFrame) {
    if (ended_) return;
    fresh_.clear();
    frontEnd_.finish(fresh_);
    encodeFresh(onFrame, true);
    ended_ = true;
}

void StreamingSynthesizer::encodeFresh(const FrameCallback& onFrame, bool ending) {
    const size_t d = static_cast<size_t>(model_.front.dim());
    for (size_t i = 0; i + d <= fresh_.size(); i += d)
        if (encoder_.push(fresh_.data() + i, latentF_.data())) emit(onFrame);
    // The stream's last frames: the encoder repeats the last input as its future context.
    if (ending && encoder_.pushed() > 0)
        while (encoder_.flush(latentF_.data())) emit(onFrame);
}

void StreamingSynthesizer::emit(const FrameCallback& onFrame) {
    latent_ = latentF_.cast<double>();
    StreamFrame f;
    f.index = emitted_;
    f.time = emitted_ * model_.front.frameSeconds();
    f.variance = decoder_.decode(latent_, params_.data(), landmarks_.data(), avatar_);
    f.params = params_.data();
    f.landmarks = landmarks_.data();
    if (model_.avatar) f.avatar = &avatar_;
    ++emitted_;
    onFrame(f);
}

}  // namespace mp::synth

#include "synth/synthesizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "gp/mlp.hpp"

namespace mp::synth {

LatentInit parseLatentInit(const std::string& name) {
    if (name == "bc") return LatentInit::BackConstraint;
    if (name == "hmm") return LatentInit::Hmm;
    throw std::invalid_argument("unknown initialisation '" + name + "' (expected bc or hmm)");
}

LatentDecoder::LatentDecoder(const Model& model)
    : model_(model), z_(model.sgplvm.visualDim()), zf_(model.sgplvm.visualDim()) {}

float LatentDecoder::decode(const gp::ConstRowRef& x, float* params, float* landmarks) {
    const double var = model_.sgplvm.predictVisual(x, z_, true);
    for (Eigen::Index i = 0; i < z_.size(); ++i) params[i] = static_cast<float>(z_[i]);
    model_.aam.shapeFromParams(params, landmarks);
    // A model whose numbers are in range can still overflow for some audio:
    // an error, never a silent NaN frame.
    bool finite = std::isfinite(static_cast<float>(var));
    for (Eigen::Index i = 0; i < z_.size(); ++i) finite = finite && std::isfinite(params[i]);
    for (int i = 0; i < 2 * model_.landmarkCount(); ++i) finite = finite && std::isfinite(landmarks[i]);
    if (!finite)
        throw std::runtime_error("synthesis produced non-finite values: the model's numbers are out of range for this audio");
    return static_cast<float>(var);
}

namespace {

void decodeAll(const Model& model, const gp::Mat& X, SynthResult& r) {
    const int T = static_cast<int>(X.rows());
    r.latent = X.cast<float>();
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> params(T, model.paramCount()),
        landmarks(T, 2 * model.landmarkCount());
    r.variance.resize(T);
    LatentDecoder decoder(model);
    for (int t = 0; t < T; ++t) r.variance[t] = decoder.decode(X.row(t), params.row(t).data(), landmarks.row(t).data());
    r.params = params;
    r.landmarks = landmarks;
}

}  // namespace

SynthResult synthesizeFeatures(const Model& model, const Eigen::MatrixXf& features, const SynthOptions& options) {
    const gp::SgplvmInference& sg = model.sgplvm;
    if (features.rows() < 1)
        throw std::invalid_argument("audio too short: not one 40 ms frame of features");
    if (features.cols() != sg.audioDim())
        throw std::invalid_argument("features have " + std::to_string(features.cols()) + " coefficients, the model " +
                                    std::to_string(sg.audioDim()));
    if (options.refineIterations < 0 || options.refineIterations > kMaxRefineIterations)
        throw std::invalid_argument("refinement iterations must be 0.." + std::to_string(kMaxRefineIterations) +
                                    ", got " + std::to_string(options.refineIterations));
    const gp::Mat Y = features.cast<double>();
    gp::Mat X;
    if (options.init == LatentInit::BackConstraint) {
        const gp::Mat U = gp::contextWindows(Y, sg.past(), sg.future());
        X.resize(Y.rows(), sg.latentDim());
        for (Eigen::Index t = 0; t < Y.rows(); ++t) sg.encode(U.row(t), X.row(t));
    } else {
        X = sg.viterbiInit(Y);
    }
    if (options.refineIterations > 0) {
        gp::LatentRefiner refiner(sg, static_cast<int>(Y.rows()));
        refiner.refine(Y, X, options.refineIterations);
    }
    SynthResult r;
    decodeAll(model, X, r);
    return r;
}

SynthResult synthesize(const Model& model, const float* pcm, size_t n, double sampleRate,
                       const SynthOptions& options) {
    return synthesizeFeatures(model, normalizedFeatures(model.mfcc, model.cmvn, pcm, n, sampleRate), options);
}

StreamingSynthesizer::StreamingSynthesizer(const Model& model, double sampleRate, int lookahead, int refineIterations)
    : model_(model),
      lookahead_(lookahead),
      iterations_(refineIterations),
      frontEnd_(model.mfcc, model.cmvn, sampleRate),
      decoder_(model),
      feats_(model.sgplvm.audioDim()),
      latent_(model.sgplvm.latentDim()),
      prev_(model.sgplvm.latentDim()),
      window_(model.sgplvm.windowFrames() * model.sgplvm.audioDim()),
      params_(model.paramCount()),
      landmarks_(2 * model.landmarkCount()) {
    if (lookahead < 0 || lookahead > kMaxLookahead)
        throw std::invalid_argument("look-ahead must be 0.." + std::to_string(kMaxLookahead) + " frames, got " +
                                    std::to_string(lookahead));
    if (refineIterations < 0 || refineIterations > kMaxRefineIterations)
        throw std::invalid_argument("refinement iterations must be 0.." + std::to_string(kMaxRefineIterations) +
                                    ", got " + std::to_string(refineIterations));
    fresh_.reserve(64 * static_cast<size_t>(model.sgplvm.audioDim()));
}

StreamingSynthesizer::~StreamingSynthesizer() = default;

int StreamingSynthesizer::latencyFrames() const { return model_.sgplvm.future() + lookahead_; }

void StreamingSynthesizer::push(const float* pcm, size_t n, const FrameCallback& onFrame) {
    if (ended_) throw std::logic_error("stream already finished");
    fresh_.clear();
    frontEnd_.push(pcm, n, fresh_);
    appendFresh();
    encodeReady();
    emitReady(onFrame);
    discardOld();
}

void StreamingSynthesizer::finish(const FrameCallback& onFrame) {
    if (ended_) return;
    fresh_.clear();
    frontEnd_.finish(fresh_);
    appendFresh();
    ended_ = true;
    encodeReady();
    emitReady(onFrame);
    // The tail: everything pending is refined jointly and emitted.
    const int pending = encoded_ - emitted_;
    if (pending > 0) emitWindow(pending, pending, onFrame);
}

void StreamingSynthesizer::appendFresh() {
    const int d = model_.sgplvm.audioDim();
    for (size_t i = 0; i + d <= fresh_.size(); i += d) {
        feats_.append(Eigen::Map<const Eigen::RowVectorXf>(fresh_.data() + i, d).cast<double>());
        ++received_;
    }
}

// Back-constraint for every frame whose audio context is complete; beyond the
// ends the window repeats the first/last frame, as gp::contextWindows does.
void StreamingSynthesizer::encodeReady() {
    const gp::SgplvmInference& sg = model_.sgplvm;
    const int d = sg.audioDim();
    while (encoded_ < received_ && (ended_ || encoded_ + sg.future() < received_)) {
        const int t = encoded_;
        for (int k = -sg.past(), j = 0; k <= sg.future(); ++k, ++j) {
            const int src = std::clamp(t + k, 0, received_ - 1);
            window_.segment(j * d, d) = feats_.row(src);
        }
        latent_.append(Eigen::RowVectorXd::Zero(sg.latentDim()));
        sg.encode(window_, latent_.row(t));
        ++encoded_;
    }
}

void StreamingSynthesizer::emitReady(const FrameCallback& onFrame) {
    // Frame t goes out once the latent points of t .. t + lookahead exist.
    while (emitted_ + lookahead_ < encoded_) emitWindow(1, lookahead_ + 1, onFrame);
}

// Refines frames [emitted_, emitted_ + windowFrames) (anchored on the last
// output) and emits the first `count` of them. Refined values stay as the
// starting point of the next window.
void StreamingSynthesizer::emitWindow(int count, int windowFrames, const FrameCallback& onFrame) {
    const int t0 = emitted_;
    if (iterations_ > 0 && lookahead_ > 0) {
        gp::LatentRefiner* refiner = nullptr;
        std::unique_ptr<gp::LatentRefiner> tail;
        if (windowFrames == lookahead_ + 1) {
            if (!refiner_) {
                refiner_ = std::make_unique<gp::LatentRefiner>(model_.sgplvm, windowFrames);
                winX_.resize(windowFrames, model_.sgplvm.latentDim());
                winY_.resize(windowFrames, model_.sgplvm.audioDim());
            }
            refiner = refiner_.get();
        } else {
            tail = std::make_unique<gp::LatentRefiner>(model_.sgplvm, windowFrames);  // end of stream only
            refiner = tail.get();
            winX_.resize(windowFrames, model_.sgplvm.latentDim());
            winY_.resize(windowFrames, model_.sgplvm.audioDim());
        }
        winX_ = latent_.rows(t0, windowFrames);
        winY_ = feats_.rows(t0, windowFrames);
        refiner->refine(winY_, winX_, iterations_, havePrev_ ? &prev_ : nullptr);
        for (int i = 0; i < windowFrames; ++i) latent_.row(t0 + i) = winX_.row(i);
    }
    for (int i = 0; i < count; ++i) {
        const int t = t0 + i;
        StreamFrame f;
        f.index = t;
        f.time = t / SynthResult::kFps;
        f.variance = decoder_.decode(latent_.row(t), params_.data(), landmarks_.data());
        f.params = params_.data();
        f.landmarks = landmarks_.data();
        prev_ = latent_.row(t);
        havePrev_ = true;
        ++emitted_;
        onFrame(f);
    }
}

void StreamingSynthesizer::discardOld() {
    const int keepFeats = std::min(emitted_, encoded_ - model_.sgplvm.past());
    feats_.dropBefore(std::max(0, keepFeats));
    latent_.dropBefore(emitted_);
}

}  // namespace mp::synth

#include "learn/regressors.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "eval/model_selection.hpp"

namespace mp::learn {

void NeuralRegressor::Options::validate() const {
    rates.validate();
    const std::string who = architecture == Architecture::Mlp ? "mlp: " : "tcn: ";
    if (past < 0) throw std::invalid_argument(who + "past must be >= 0");
    if (future < 0 || future > 2 * rates.perVideoFrame)
        throw std::invalid_argument(who + "future must be in [0, 2 video frames] = [0, " +
                                    std::to_string(2 * rates.perVideoFrame) + "] audio frames");
    if (!(validationFraction >= 0 && validationFraction < 1))
        throw std::invalid_argument(who + "validationFraction must be in [0, 1)");
    training.validate();
}

NeuralRegressor::NeuralRegressor(Options options) : options_(std::move(options)) { options_.validate(); }

nn::Spec NeuralRegressor::spec(int audioWidth, int visualWidth) const {
    const Options& o = options_;
    if (o.architecture == Architecture::Mlp) return nn::mlpSpec(audioWidth, o.past, o.future, o.hidden, visualWidth);
    return nn::tcnSpec(audioWidth, o.channels, o.blocks, visualWidth, o.kernel, o.future);
}

namespace {

nn::Frames toFrames(const Eigen::MatrixXd& m) { return m.cast<float>(); }

void requirePairs(const std::string& method, const synth::FrameRates& rates, const std::vector<Eigen::MatrixXd>& audio,
                  const std::vector<Eigen::MatrixXd>& visual) {
    if (rates.perVideoFrame == 1) return eval::requireTrainingPairs(method, audio, visual);
    const std::string where = method + " train: ";
    if (audio.empty() || audio.size() != visual.size())
        throw std::invalid_argument(where + "needs as many (> 0) audio as visual sequences");
    for (size_t i = 0; i < audio.size(); ++i) {
        const long want = rates.videoFrames(long(audio[i].rows()));
        if (std::abs(long(visual[i].rows()) - want) > 1 || visual[i].rows() == 0)
            throw std::invalid_argument(where + "sequence " + std::to_string(i) + " has " +
                                        std::to_string(audio[i].rows()) + " audio frames, so " +
                                        std::to_string(want) + " video frames, but " +
                                        std::to_string(visual[i].rows()) + " visual rows");
        if (audio[i].cols() != audio[0].cols() || visual[i].cols() != visual[0].cols())
            throw std::invalid_argument(where + "sequence " + std::to_string(i) + " differs in feature width");
        if (!audio[i].allFinite()) throw std::invalid_argument(where + "sequence " + std::to_string(i) +
                                                               " has NaN or infinite audio");
    }
}

}  // namespace

void NeuralRegressor::train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) {
    requirePairs(name(), options_.rates, audio, visual);
    audioScale_ = eval::Standardiser(audio);
    // Visual statistics over the finite rows.
    const Eigen::Index P = visual[0].cols();
    Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(P), sq = Eigen::RowVectorXd::Zero(P);
    double n = 0;
    for (const auto& v : visual)
        for (Eigen::Index t = 0; t < v.rows(); ++t)
            if (v.row(t).allFinite()) sum += v.row(t), sq += v.row(t).cwiseAbs2(), n += 1;
    if (n < 2) throw std::invalid_argument(name() + " train: fewer than 2 frames with finite visual parameters");
    visualMean_ = sum / n;
    visualScale_ = (sq / n - visualMean_.cwiseAbs2()).cwiseMax(0).cwiseSqrt();
    for (Eigen::Index k = 0; k < P; ++k)
        if (!(visualScale_[k] > 0)) visualScale_[k] = 1;

    std::vector<Sample> samples;
    for (size_t i = 0; i < audio.size(); ++i) {
        Sample s;
        s.inputs = toFrames(audioScale_.apply(audio[i]));
        const Eigen::MatrixXd z = synth::visualAtEncoderFrames(visual[i], audio[i].rows(), options_.rates);
        Eigen::MatrixXd scaled = (z.rowwise() - visualMean_).array().rowwise() / visualScale_.array();
        s.mask.resize(size_t(z.rows()));
        for (Eigen::Index t = 0; t < z.rows(); ++t) {
            s.mask[size_t(t)] = z.row(t).allFinite();
            if (!s.mask[size_t(t)]) scaled.row(t).setZero();
        }
        s.targets = toFrames(scaled);
        samples.push_back(std::move(s));
    }
    auto fit = std::make_shared<std::vector<Sample>>();
    std::vector<Sample> held;
    if (options_.validationFraction > 0 && samples.size() >= 2) {
        const eval::ValidationSplit split =
            eval::splitForValidation(samples.size(), options_.validationFraction, options_.seed);
        for (size_t i : split.fit) fit->push_back(samples[i]);
        for (size_t i : split.validation) held.push_back(samples[i]);
    } else {
        *fit = std::move(samples);
    }
    Encoder encoder(spec(int(audio[0].cols()), int(P)), options_.encoder);
    result_ = learn::train(encoder, fit->size(), fixedSamples(fit), options_.training, held, options_.onEpoch);
    network_ = result_.network;
    trained_ = true;
}

Eigen::MatrixXd NeuralRegressor::predict(const Eigen::MatrixXd& audio) const {
    eval::requirePredictInput(name(), trained_, network_.inputs(), audio);
    const nn::Frames out = network_.forward(toFrames(audioScale_.apply(audio)));
    const long V = options_.rates.videoFrames(long(audio.rows()));
    Eigen::MatrixXd z(V, out.cols());
    for (long t = 0; t < V; ++t) z.row(t) = out.row(options_.rates.encoderFrame(t)).cast<double>();
    return (z.array().rowwise() * visualScale_.array()).rowwise() + visualMean_.array();
}

// Settings chosen on GRID s1 training clips only (50 fitting, 30 scoring, three
// disjoint draws from splits/train.txt): dropout 0.1-0.5, weight decay 0-20,
// learning rate, width, depth, past context, batch size and epochs. Dropout
// and AdamW's decay mattered most; with them the TCN's lowest validation loss
// comes late (epoch 60-80 of 100), so 100 epochs with early stopping suffice.
NeuralRegressor::Options mlpOptions(const synth::FrameRates& rates, uint64_t seed) {
    NeuralRegressor::Options o;
    o.architecture = NeuralRegressor::Architecture::Mlp;
    o.rates = rates;
    o.past = 3 * rates.perVideoFrame;
    o.future = 2 * rates.perVideoFrame;
    o.encoder.dropout = 0.4;
    o.encoder.weightDecay = 1;
    o.encoder.seed = seed;
    o.training.epochs = 100;
    o.training.batchSize = 8;
    o.training.learningRate = 1e-3;
    o.training.seed = seed;
    o.seed = seed;
    return o;
}

NeuralRegressor::Options tcnOptions(const synth::FrameRates& rates, uint64_t seed) {
    NeuralRegressor::Options o;
    o.architecture = NeuralRegressor::Architecture::Tcn;
    o.rates = rates;
    o.future = 2 * rates.perVideoFrame;
    o.encoder.dropout = 0.3;
    o.encoder.weightDecay = 5;
    o.encoder.seed = seed;
    o.training.epochs = 100;
    o.training.batchSize = 8;
    o.training.learningRate = 2e-3;
    o.training.seed = seed;
    o.seed = seed;
    return o;
}

}  // namespace mp::learn

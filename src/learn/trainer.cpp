#include "learn/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

#include "learn/torch_hooks.hpp"
#include "learn/torch_net.hpp"

namespace mp::learn {

Sampler fixedSamples(std::shared_ptr<const std::vector<Sample>> samples) {
    return [samples](int, size_t i) { return samples->at(i); };
}

std::shared_ptr<const TorchHooks> outputLossHooks(OutputLoss loss) {
    if (!loss) throw std::invalid_argument("outputLossHooks: no loss");
    auto hooks = std::make_shared<TorchHooks>();
    hooks->extraLoss = [loss = std::move(loss)](const Batch& b) {
        OutputBatch view;
        const torch::Tensor mask = b.mask.to(torch::kUInt8).contiguous();
        for (int64_t i = 0; i < b.predictions.size(0); ++i) {
            view.predictions.push_back(toFrames(b.predictions[i]));
            const uint8_t* m = mask[i].data_ptr<uint8_t>();
            view.mask.emplace_back(m, m + mask.size(1));
        }
        view.sequences = b.sequences;
        view.firstFrame = b.firstFrame;
        view.epoch = b.epoch;
        view.validation = b.validation;
        std::vector<nn::Frames> grad(view.predictions.size());
        const double value = loss(view, grad);
        torch::Tensor g = torch::zeros_like(b.predictions);
        for (size_t i = 0; i < grad.size(); ++i) {
            if (grad[i].rows() != view.predictions[i].rows() || grad[i].cols() != view.predictions[i].cols())
                throw std::invalid_argument("output loss: dPredictions " + std::to_string(i) +
                                            " does not have its prediction's shape");
            g[int64_t(i)].copy_(toTensor(grad[i]));
        }
        // Value `value`, gradient g wrt the predictions.
        const torch::Tensor linear = (b.predictions * g).sum();
        return linear - linear.detach() + value;
    };
    return hooks;
}

void TrainOptions::validate() const {
    auto require = [](bool ok, const char* what) {
        if (!ok) throw std::invalid_argument(std::string("TrainOptions: ") + what);
    };
    require(epochs >= 1, "epochs must be >= 1");
    require(batchSize >= 1, "batchSize must be >= 1");
    require(cropFrames >= 0, "cropFrames must be >= 0");
    require(learningRate > 0 && std::isfinite(learningRate), "learningRate must be > 0");
    require(warmupFraction >= 0 && warmupFraction < 1, "warmupFraction must be in [0, 1)");
    require(targetWeight >= 0 && std::isfinite(targetWeight), "targetWeight must be >= 0");
    require(targetWeight > 0 || (hooks && hooks->extraLoss), "targetWeight 0 needs an extraLoss hook");
    require(patience >= 0, "patience must be >= 0");
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Learning rate at fraction `t` in [0, 1] of all steps.
double scheduledRate(const TrainOptions& o, double t) {
    const double peak = o.learningRate, floor = peak * 1e-4;
    auto cosine = [&](double from, double to, double u) { return to + (from - to) * 0.5 * (1 + std::cos(M_PI * u)); };
    if (o.schedule == Schedule::Cosine) return cosine(peak, floor, t);
    if (t < o.warmupFraction) return peak / 25 + (peak - peak / 25) * t / o.warmupFraction;
    return cosine(peak, floor, (t - o.warmupFraction) / (1 - o.warmupFraction));
}

void checkSample(const Sample& s, const nn::Spec& spec, Eigen::Index targetWidth, const std::string& what) {
    auto fail = [&](const std::string& why) { throw std::invalid_argument("train: " + what + ": " + why); };
    const Eigen::Index T = s.inputs.rows();
    if (T == 0) fail("no frames");
    if (s.inputs.cols() != spec.inputs)
        fail("inputs have " + std::to_string(s.inputs.cols()) + " columns, the network " +
             std::to_string(spec.inputs));
    if (s.targets.rows() != T) fail("targets have " + std::to_string(s.targets.rows()) + " rows for " +
                                    std::to_string(T) + " input frames");
    if (s.targets.cols() != targetWidth)
        fail("targets have " + std::to_string(s.targets.cols()) + " columns, expected " + std::to_string(targetWidth));
    if (!s.mask.empty() && Eigen::Index(s.mask.size()) != T) fail("the mask does not have one entry per frame");
    if (!s.inputs.allFinite()) fail("inputs contain NaN or infinity");
    for (Eigen::Index n = 0; n < T; ++n)
        if ((s.mask.empty() || s.mask[size_t(n)]) && !s.targets.row(n).allFinite())
            fail("the target of scored frame " + std::to_string(n) + " is not finite");
}

// Aligned tensors of a batch: input window b covers frames [first_b + F, ...)
// of the sequence extended by its last frame; prediction m of the causal net
// is frame m + first_b. A crop [s, s + L) of predictions takes the input from
// s + F - history, so each scored prediction sees its full receptive field
// (or the true start of the sequence), as in Network::forward.
struct BatchTensors {
    torch::Tensor input, targets, mask;  // [B, D, W], [B, W, K], [B, W]
    std::vector<long> firstFrame;
    long frames = 0;
    double scored = 0;
};

BatchTensors makeBatch(const std::vector<const Sample*>& samples, const nn::Spec& spec, Eigen::Index K, int crop,
                       std::mt19937_64& rng) {
    const int F = spec.future, H = spec.history(), D = spec.inputs;
    struct Window {
        long from, to, s, L;  // input frames [from, to) of the extended sequence; predictions [s, s + L)
    };
    std::vector<Window> windows;
    long widest = 0;
    for (const Sample* x : samples) {
        const long T = long(x->inputs.rows());
        long s = 0, L = T;
        if (crop > 0 && T > crop) {
            L = crop;
            s = std::uniform_int_distribution<long>(0, T - crop)(rng);
        }
        const Window w{std::max(0L, s + F - H), s + L + F, s, L};
        windows.push_back(w);
        widest = std::max(widest, w.to - w.from);
    }
    const int64_t B = int64_t(samples.size()), W = widest;
    std::vector<float> input(size_t(B * W * D), 0.f), targets(size_t(B * W * K), 0.f), mask(size_t(B * W), 0.f);
    BatchTensors b;
    for (int64_t i = 0; i < B; ++i) {
        const Sample& x = *samples[size_t(i)];
        const Window& w = windows[size_t(i)];
        const long T = long(x.inputs.rows());
        for (long f = w.from; f < w.to; ++f)
            std::copy_n(x.inputs.row(std::min(f, T - 1)).data(), D, &input[size_t((i * W + f - w.from) * D)]);
        const long first = w.from - F;  // frame of prediction 0
        for (long n = w.s; n < w.s + w.L; ++n) {
            if (!x.mask.empty() && !x.mask[size_t(n)]) continue;
            const int64_t m = i * W + n - first;
            mask[size_t(m)] = 1;
            std::copy_n(x.targets.row(n).data(), K, targets.data() + m * K);
            b.scored += 1;
        }
        b.firstFrame.push_back(first);
        b.frames += w.to - w.from;
    }
    auto tensor = [](std::vector<float>& v, std::vector<int64_t> shape) {
        return torch::from_blob(v.data(), shape, torch::kFloat32).clone();
    };
    b.input = tensor(input, {B, W, D}).transpose(1, 2).contiguous();
    b.targets = tensor(targets, {B, W, int64_t(K)});
    b.mask = tensor(mask, {B, W});
    return b;
}

struct BatchLoss {
    torch::Tensor loss;
    double scored = 0;
};

BatchLoss batchLoss(TorchNet& net, const BatchTensors& b, const std::vector<size_t>& indices,
                    const TrainOptions& o, int epoch, bool validation) {
    Batch batch;
    batch.predictions = net->forward(b.input).transpose(1, 2);
    batch.targets = b.targets;
    batch.mask = b.mask;
    batch.sequences = indices;
    batch.firstFrame = b.firstFrame;
    batch.epoch = epoch;
    batch.validation = validation;
    torch::Tensor loss = torch::zeros({});
    if (o.targetWeight > 0 && b.scored > 0) {
        const torch::Tensor err = (batch.predictions - b.targets) * b.mask.unsqueeze(2);
        loss = o.targetWeight * err.pow(2).sum() / (b.scored * double(b.targets.size(2)));
    }
    if (o.hooks && o.hooks->extraLoss) loss = loss + o.hooks->extraLoss(batch);
    return {loss, b.scored};
}

}  // namespace

TrainResult train(Encoder& encoder, size_t sequences, const Sampler& sample, const TrainOptions& o,
                  const std::vector<Sample>& validation, const EpochCallback& onEpoch) {
    o.validate();
    if (sequences == 0) throw std::invalid_argument("train: no training sequences");
    if (!sample) throw std::invalid_argument("train: no sampler");
    Encoder::Impl& im = encoder.impl();
    const nn::Spec& spec = im.spec;
    at::set_num_threads(im.options.threads);
    torch::manual_seed(o.seed);
    std::mt19937_64 rng(o.seed);
    const auto start = std::chrono::steady_clock::now();
    auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };

    // Target width: the network's outputs, unless the hooks' loss is all (then the first sample's).
    Eigen::Index K = spec.outputs();
    const long stepsPerEpoch = long((sequences + size_t(o.batchSize) - 1) / size_t(o.batchSize));
    const long totalSteps = stepsPerEpoch * o.epochs;
    long step = 0;

    TrainResult r;
    r.bestValidationLoss = kNaN;
    int sinceBest = 0;
    bool widthKnown = o.targetWeight > 0;
    for (int epoch = 0; epoch < o.epochs; ++epoch) {
        std::vector<size_t> order(sequences);
        std::iota(order.begin(), order.end(), 0);
        std::shuffle(order.begin(), order.end(), rng);
        double lossSum = 0, scoredSum = 0, lr = 0;
        long frames = 0;
        im.net->train();
        for (size_t b0 = 0; b0 < sequences; b0 += size_t(o.batchSize)) {
            const std::vector<size_t> idx(order.begin() + long(b0),
                                          order.begin() + long(std::min(sequences, b0 + size_t(o.batchSize))));
            std::vector<Sample> batch;
            std::vector<const Sample*> ptrs;
            for (size_t i : idx) batch.push_back(sample(epoch, i));
            for (size_t k = 0; k < batch.size(); ++k) {
                if (!widthKnown) K = batch[k].targets.cols(), widthKnown = true;
                checkSample(batch[k], spec, K, "training sequence " + std::to_string(idx[k]));
                ptrs.push_back(&batch[k]);
            }
            const BatchTensors bt = makeBatch(ptrs, spec, K, o.cropFrames, rng);
            lr = scheduledRate(o, double(step++) / double(std::max(1L, totalSteps - 1)));
            im.setLearningRate(lr);
            const BatchLoss bl = batchLoss(im.net, bt, idx, o, epoch, false);
            if (bl.loss.requires_grad()) {  // not when no frame of the batch is scored
                im.optimizer->zero_grad();
                bl.loss.backward();
                im.optimizer->step();
            }
            lossSum += bl.loss.item<double>() * bl.scored;
            scoredSum += bl.scored;
            frames += bt.frames;
        }
        im.optimizer->zero_grad();

        EpochReport e;
        e.epoch = epoch;
        e.epochs = o.epochs;
        e.trainLoss = scoredSum > 0 ? lossSum / scoredSum : kNaN;
        e.learningRate = lr;
        e.frames = frames;
        e.validationLoss = kNaN;
        if (!validation.empty()) {
            torch::NoGradGuard noGrad;
            im.net->eval();
            double vSum = 0, vScored = 0;
            for (size_t b0 = 0; b0 < validation.size(); b0 += size_t(o.batchSize)) {
                std::vector<const Sample*> ptrs;
                std::vector<size_t> idx;
                for (size_t i = b0; i < std::min(validation.size(), b0 + size_t(o.batchSize)); ++i) {
                    checkSample(validation[i], spec, K, "validation sequence " + std::to_string(i));
                    ptrs.push_back(&validation[i]);
                    idx.push_back(i);
                }
                const BatchLoss bl = batchLoss(im.net, makeBatch(ptrs, spec, K, 0, rng), idx, o, epoch, true);
                vSum += bl.loss.item<double>() * bl.scored;
                vScored += bl.scored;
            }
            e.validationLoss = vScored > 0 ? vSum / vScored : kNaN;
        }
        const bool better = validation.empty() || !(e.validationLoss >= r.bestValidationLoss);
        if (better) {
            r.network = encoder.network();
            r.bestEpoch = epoch;
            r.bestValidationLoss = e.validationLoss;
            sinceBest = 0;
        } else {
            ++sinceBest;
        }
        e.elapsed = seconds();
        e.eta = e.elapsed / (epoch + 1) * (o.epochs - epoch - 1);
        r.history.push_back(e);
        if (onEpoch) onEpoch(e);
        if (o.patience > 0 && sinceBest >= o.patience) break;
    }
    encoder.setNetwork(r.network);
    r.seconds = seconds();
    return r;
}

}  // namespace mp::learn

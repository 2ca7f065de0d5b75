#pragma once
// Supervised training of an Encoder on sequences (native, libtorch; no torch
// in this header). Each epoch asks the caller for every training sequence
// afresh, so a different augmented copy (VTLP warp, TTS voice) can come each
// time; sequences are shuffled into batches, each cropped to at most
// cropFrames predicted frames, and the loss is the mean squared error over the
// frames the mask scores. AdamW with a one-cycle or cosine learning rate;
// with validation sequences the weights of the best epoch are kept.
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "learn/encoder.hpp"

namespace mp::learn {

// One sequence: inputs T x D, targets T x K (row n is frame n's target),
// mask [T] with 1 where frame n is scored (empty: every frame).
struct Sample {
    nn::Frames inputs, targets;
    std::vector<uint8_t> mask;
};

// Training sequence `index` (0 .. count-1) for `epoch` (0-based).
using Sampler = std::function<Sample(int epoch, size_t index)>;
// The same samples every epoch.
Sampler fixedSamples(std::shared_ptr<const std::vector<Sample>> samples);

enum class Schedule {
    OneCycle,  // linear warm-up from lr/25 over warmupFraction of the steps, cosine down to lr/1e4
    Cosine,    // cosine from lr down to lr/1e4
};

struct TorchHooks;  // learn/torch_hooks.hpp: losses on the output tensor, in torch

// A step's batch for a loss computed without torch: row b holds positions
// m = 0 .. L-1, frame m + firstFrame[b] of training sequence sequences[b]
// (of the validation sequences when `validation`);
// mask[b][m] is 1 where that frame is scored (inside the sequence, the crop
// and the sample's mask).
struct OutputBatch {
    std::vector<nn::Frames> predictions;  // L x outputs per row
    std::vector<std::vector<uint8_t>> mask;
    std::vector<size_t> sequences;
    std::vector<long> firstFrame;
    int epoch = 0;
    bool validation = false;
};
// Returns the loss and writes dLoss/dPredictions (the predictions' shapes).
using OutputLoss = std::function<double(const OutputBatch& batch, std::vector<nn::Frames>& dPredictions)>;
// The hooks that add such a loss (e.g. through the GP's predictive mean in
// Eigen) to the training objective.
std::shared_ptr<const TorchHooks> outputLossHooks(OutputLoss loss);

struct TrainOptions {
    int epochs = 100;
    int batchSize = 8;       // sequences per step
    int cropFrames = 0;      // predicted frames per sequence and step; 0: whole sequences
    double learningRate = 3e-3;  // peak
    Schedule schedule = Schedule::OneCycle;
    double warmupFraction = 0.3;
    double targetWeight = 1;  // of the MSE on the targets; 0: train by the hooks' loss alone
    int patience = 0;         // with validation: stop after this many epochs without a better one (0: never)
    uint64_t seed = 1;        // shuffling, crops and dropout (torch::manual_seed)
    std::shared_ptr<const TorchHooks> hooks;

    void validate() const;  // std::invalid_argument naming the field
};

struct EpochReport {
    int epoch = 0, epochs = 0;
    double trainLoss = 0;       // mean over the epoch's batches, weighted by scored frames
    double validationLoss = 0;  // NaN without validation sequences
    double learningRate = 0;    // at the epoch's last step
    double elapsed = 0, eta = 0;  // seconds
    long frames = 0;            // input frames run forward this epoch
};
using EpochCallback = std::function<void(const EpochReport&)>;

struct TrainResult {
    nn::Network network;    // the best epoch's (the last without validation)
    int bestEpoch = 0;
    double bestValidationLoss = 0;  // NaN without validation
    std::vector<EpochReport> history;
    double seconds = 0;
};

// Trains `encoder` in place (it ends with the returned weights). Loss on the
// validation sequences is the same objective without dropout, over whole
// sequences. Throws std::invalid_argument naming the sequence for a sample of
// the wrong width, targets or mask of the wrong length, or non-finite values.
TrainResult train(Encoder& encoder, size_t sequences, const Sampler& sample, const TrainOptions& options,
                  const std::vector<Sample>& validation = {}, const EpochCallback& onEpoch = {});

}  // namespace mp::learn

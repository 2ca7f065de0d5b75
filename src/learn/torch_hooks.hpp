#pragma once
// What a caller with torch code of its own (e.g. a loss through the GP's
// predictive mean written in torch) can add to learn::train; a loss computed
// in Eigen goes through outputLossHooks (trainer.hpp) instead. Including this
// header brings in libtorch: keep it to the few translation units that need it.
#include <torch/types.h>

#include <functional>
#include <vector>

namespace mp::learn {

// One step's batch, aligned frame by frame: position m of row b is frame
// m + firstFrame[b] of sequence sequences[b] (an index into the validation
// sequences when `validation`); positions outside a sequence, and frames the
// crop or the sample's mask leave out, have mask 0.
struct Batch {
    torch::Tensor predictions;  // [B, L, outputs], requires grad (except while validating)
    torch::Tensor targets;      // [B, L, K] float32
    torch::Tensor mask;         // [B, L] float32, 1 = scored
    std::vector<size_t> sequences;
    std::vector<long> firstFrame;
    int epoch = 0;
    bool validation = false;  // true while scoring the validation sequences
};

struct TorchHooks {
    // A scalar added to targetWeight * MSE before back-propagation.
    std::function<torch::Tensor(const Batch&)> extraLoss;
};

}  // namespace mp::learn

#pragma once
// Private to src/learn: the torch module of an nn::Spec, and the state
// behind learn::Encoder. Includes libtorch: only src/learn's torch
// translation units (torch_net.cpp, trainer.cpp) include this.
#include <torch/torch.h>

#include "learn/encoder.hpp"

namespace mp::learn {

class TorchNetImpl : public torch::nn::Module {
public:
    TorchNetImpl(const nn::Spec& spec, double dropout);
    // [B, inputs, L] -> [B, outputs, L]: the causal outputs (no future shift);
    // dropout after every activation in training mode.
    torch::Tensor forward(torch::Tensor x);
    const std::vector<torch::nn::Conv1d>& convs() const { return convs_; }

private:
    torch::Tensor run(const std::vector<nn::Layer>& layers, torch::Tensor x, size_t& conv);
    nn::Spec spec_;
    double dropout_;
    std::vector<torch::nn::Conv1d> convs_;
};
TORCH_MODULE(TorchNet);

struct Encoder::Impl {
    Impl(const nn::Spec& spec, const EncoderOptions& options);
    nn::Spec spec;
    EncoderOptions options;
    TorchNet net;
    std::unique_ptr<torch::optim::AdamW> optimizer;  // weights decayed, biases not
    torch::Tensor lastPredictions;                   // [B, L, outputs] of the last forward
    std::vector<Eigen::Index> lastLengths;

    void setLearningRate(double lr);
};

// Rows of `x` as a [T, D] float tensor (a copy).
torch::Tensor toTensor(const nn::Frames& x);
// A 2-D float tensor as frames (a copy).
nn::Frames toFrames(const torch::Tensor& t);

}  // namespace mp::learn

#pragma once
// An nn::Network being trained with libtorch (native only). This header has
// no torch in it, so its users compile fast; the torch module lives in
// torch_net.cpp. Built from an nn::Spec, the module has the same layers and
// the same weight layout, so network() exports exactly what nn::Network's
// forward (portable, native and WASM) then computes.
//
// For joint training with an objective computed elsewhere (the GP-LVM's
// gradient wrt its latent points): forward(), the caller's dL/dPredictions,
// backward(), then step() (AdamW) or, for a batch optimiser such as SCG,
// gradient() and setParameters().
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "nn/network.hpp"

namespace mp::learn {

struct EncoderOptions {
    double dropout = 0;      // after every activation, in training forwards
    double weightDecay = 0;  // AdamW's decoupled decay of the conv weights (not the biases)
    uint64_t seed = 1;       // initial weights (PyTorch's default Conv1d initialisation)
    int threads = 1;         // at::set_num_threads: process-wide, set at construction
};

class Encoder {
public:
    explicit Encoder(const nn::Spec& spec, const EncoderOptions& options = {});
    explicit Encoder(const nn::Network& initial, const EncoderOptions& options = {});
    ~Encoder();
    Encoder(Encoder&&) noexcept;
    Encoder& operator=(Encoder&&) noexcept;

    const nn::Spec& spec() const;

    // Predictions as nn::Network::forward makes them (T_i x outputs), for
    // all sequences in one padded batch. The graph is kept for backward().
    std::vector<nn::Frames> forward(const std::vector<nn::Frames>& inputs, bool withDropout = false);
    // Adds dL/dWeights for dL/dPredictions of the last forward (same shapes).
    void backward(const std::vector<nn::Frames>& dPredictions);
    // One AdamW step at `learningRate` on the accumulated gradient, which it clears.
    void step(double learningRate);
    void zeroGradient();

    // All weights and biases as one vector (conv by conv: weight in
    // PyTorch's order, then bias), the accumulated gradient in the same order.
    Eigen::VectorXd parameters() const;
    void setParameters(const Eigen::VectorXd& p);
    Eigen::VectorXd gradient() const;

    nn::Network network() const;                // export
    void setNetwork(const nn::Network& network);  // import (same spec)

    struct Impl;  // torch_net.hpp; for src/learn's torch code
    Impl& impl() { return *impl_; }

private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace mp::learn

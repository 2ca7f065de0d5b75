#pragma once
// A network of nn::Spec with its weights (f32): offline forward over a whole
// sequence, save/load in a container, and the compiled step list that the
// streaming forward (nn/streaming.hpp) shares.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "nn/spec.hpp"

namespace mp::io {
class Container;
}

namespace mp::nn {

// Frames, one per row (T x channels), as the container stores matrices.
using Frames = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct ConvWeights {
    // out x (kernel * in): column j * in + c weighs channel c of the input
    // frame (kernel - 1 - j) * dilation frames back (tap 0 the oldest), so an
    // output frame is weights * [taps, oldest first] + bias. That is
    // PyTorch's Conv1d weight[o][c][j] at (o, j * in + c). Column-major: a
    // streamed frame's product then runs down contiguous columns, which the
    // compiler vectorises in WASM (Eigen 3.4 has no WASM SIMD kernels):
    // measured 1.5-2x faster there than row-major, the same natively.
    Eigen::MatrixXf weights;
    Eigen::VectorXf bias;
};

// How save() stores the weights: f16 halves the file (biases stay f32).
enum class WeightFormat { F32, F16 };

// The spec flattened to what both forwards execute.
struct Step {
    enum class Op { Conv, Relu, Tanh, Save, Add } op;
    int index = 0;  // Conv: conv number; Save/Add: residual slot
};

class Network {
public:
    Network() = default;
    // Validates the spec (std::invalid_argument); weights start at zero.
    explicit Network(Spec spec);

    const Spec& spec() const { return spec_; }
    int inputs() const { return spec_.inputs; }
    int outputs() const { return outputs_; }
    int future() const { return spec_.future; }
    int64_t multiplyAdds() const { return multiplyAdds_; }  // per frame
    int64_t parameterCount() const { return parameterCount_; }

    // The conv layers in spec order (depth first).
    int convCount() const { return int(convs_.size()); }
    const Layer& convLayer(int i) const { return convLayers_.at(size_t(i)); }
    ConvWeights& conv(int i) { return convs_.at(size_t(i)); }
    const ConvWeights& conv(int i) const { return convs_.at(size_t(i)); }
    const std::vector<Step>& steps() const { return steps_; }
    int residualSlots() const { return slots_; }

    // T x inputs -> T x outputs (T >= 1): row n is the causal output at frame
    // n + future of the input extended by its last frame repeated `future`
    // times. Throws std::invalid_argument on a wrong width or no frames.
    Frames forward(const Eigen::Ref<const Frames>& x) const;

    // Under `prefix`: metadata <prefix>nn_version, inputs, future, weights
    // ("f32" or "f16"); i32 <prefix>layers [L, 6] (kind, in, out, kernel,
    // dilation, rows of its body; a residual's body rows follow it); per conv
    // i, <prefix>conv<i>/w [out, in, kernel] (f32, or f16 bits as i16) and
    // <prefix>conv<i>/b [out] f32.
    void save(io::Container& c, const std::string& prefix, WeightFormat format = WeightFormat::F32) const;
    // Throws io::FormatError naming the field for a missing, inconsistent,
    // out-of-bounds (checked before allocating) or non-finite part.
    static Network load(const io::Container& c, const std::string& prefix);

    static constexpr int kVersion = 1;

private:
    void compile(const std::vector<Layer>& layers);

    Spec spec_;
    int outputs_ = 0, slots_ = 0;
    int64_t multiplyAdds_ = 0, parameterCount_ = 0;
    std::vector<Layer> convLayers_;  // copies, so a Network copies safely
    std::vector<ConvWeights> convs_;
    std::vector<Step> steps_;
};

}  // namespace mp::nn

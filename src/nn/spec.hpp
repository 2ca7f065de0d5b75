#pragma once
// The shape of a small causal network over a sequence of frames (T x D, one
// row per frame): a list of layers, each mapping frame n from frames <= n.
//   conv      causal dilated 1-D convolution, in -> out channels, kernel k,
//             dilation d: frame n reads input frames n - (k-1-j) d, j = 0..k-1
//             (zeros before the first frame); k = 1 is a per-frame linear map
//   relu, tanh
//   residual  h + body(h), body a list of layers that keeps the width
// `future` frames of look-ahead: the prediction for frame n is the causal
// output at frame n + future. A TCN and a window MLP are both such lists
// (tcnSpec, mlpSpec). Weights live in nn::Network; this is the shape only.
#include <cstdint>
#include <string>
#include <vector>

namespace mp::nn {

// Codes as stored in files (Network::save); never renumber.
enum class LayerKind : int32_t { Conv = 1, Relu = 2, Tanh = 3, Residual = 4 };

struct Layer {
    LayerKind kind = LayerKind::Relu;
    int in = 0, out = 0, kernel = 1, dilation = 1;  // conv only
    std::vector<Layer> body;                        // residual only

    static Layer conv(int in, int out, int kernel = 1, int dilation = 1);
    static Layer relu();
    static Layer tanh();
    static Layer residual(std::vector<Layer> body);

    bool operator==(const Layer& o) const {
        return kind == o.kind && in == o.in && out == o.out && kernel == o.kernel && dilation == o.dilation &&
               body == o.body;
    }
    bool operator!=(const Layer& o) const { return !(*this == o); }
};

// Bounds every spec must keep: they make a file's spec safe to allocate for
// before any weight is read (a 256-layer net of 4096 channels would not be).
namespace limits {
inline constexpr int kMaxWidth = 4096;  // channels of any layer, inputs
inline constexpr int kMaxKernel = 64;
inline constexpr int kMaxDilation = 1 << 14;
inline constexpr int kMaxHistory = 1 << 16;  // frames of past context
inline constexpr int kMaxFuture = 1024;
inline constexpr int kMaxLayers = 1024;  // counting nested ones
inline constexpr int kMaxDepth = 8;      // residual nesting
inline constexpr int64_t kMaxParameters = int64_t(1) << 26;
}  // namespace limits

struct Spec {
    int inputs = 0;
    int future = 0;
    std::vector<Layer> layers;

    // Throws std::invalid_argument naming the layer (e.g. "layer 3.1") and
    // the field: non-positive sizes, a conv whose input width is not the
    // previous layer's output, a residual body that changes the width, an
    // empty network or body, anything beyond `limits`.
    void validate() const;
    int outputs() const;        // width of the last layer's output (spec must be valid)
    int history() const;        // past frames an output depends on: sum over convs of (k - 1) d
    int64_t multiplyAdds() const;    // per frame: sum over convs of k * in * out (bias, ReLU, residual adds not counted)
    int64_t parameterCount() const;  // weights and biases

    bool operator==(const Spec& o) const { return inputs == o.inputs && future == o.future && layers == o.layers; }
    bool operator!=(const Spec& o) const { return !(*this == o); }
};

// Causal dilated TCN: a 1x1 conv inputs -> channels; `blocks` residual blocks,
// block i = residual(conv(channels, channels, kernel, 2^i), relu); a 1x1 conv
// channels -> outputs.
Spec tcnSpec(int inputs, int channels, int blocks, int outputs, int kernel = 3, int future = 0);
// Window MLP over frames n - past .. n + future: a conv of kernel past + 1 +
// future (the window), then relu and a 1x1 conv per further hidden layer, then
// relu and a 1x1 conv to the outputs.
Spec mlpSpec(int inputs, int past, int future, const std::vector<int>& hidden, int outputs);

}  // namespace mp::nn

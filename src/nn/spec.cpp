#include "nn/spec.hpp"

#include <stdexcept>

namespace mp::nn {

Layer Layer::conv(int in, int out, int kernel, int dilation) {
    Layer l;
    l.kind = LayerKind::Conv;
    l.in = in, l.out = out, l.kernel = kernel, l.dilation = dilation;
    return l;
}

Layer Layer::relu() { return Layer{}; }

Layer Layer::tanh() {
    Layer l;
    l.kind = LayerKind::Tanh;
    return l;
}

Layer Layer::residual(std::vector<Layer> body) {
    Layer l;
    l.kind = LayerKind::Residual;
    l.body = std::move(body);
    return l;
}

namespace {

struct Tally {
    int layers = 0;
    int64_t history = 0, multiplyAdds = 0, parameters = 0;
};

[[noreturn]] void fail(const std::string& where, const std::string& what) {
    throw std::invalid_argument("nn spec: " + where + ": " + what);
}

void requireRange(const std::string& where, const char* field, int v, int lo, int hi) {
    if (v < lo || v > hi)
        fail(where, std::string(field) + " is " + std::to_string(v) + ", must be in [" + std::to_string(lo) + ", " +
                        std::to_string(hi) + "]");
}

// Checks `layers` applied to frames of `width` channels; returns the output width.
int check(const std::vector<Layer>& layers, int width, const std::string& path, int depth, Tally& t) {
    if (layers.empty()) fail(path.empty() ? "network" : "layer " + path, "has no layers");
    for (size_t i = 0; i < layers.size(); ++i) {
        const Layer& l = layers[i];
        const std::string name = (path.empty() ? "" : path + ".") + std::to_string(i);
        const std::string where = "layer " + name;
        if (++t.layers > limits::kMaxLayers) fail(where, "more than " + std::to_string(limits::kMaxLayers) + " layers");
        const bool conv = l.kind == LayerKind::Conv, residual = l.kind == LayerKind::Residual;
        if (!conv && !residual && l.kind != LayerKind::Relu && l.kind != LayerKind::Tanh)
            fail(where, "unknown kind " + std::to_string(int32_t(l.kind)));
        if (!residual && !l.body.empty()) fail(where, "only a residual layer has a body");
        if (!conv && (l.in != 0 || l.out != 0 || l.kernel != 1 || l.dilation != 1))
            fail(where, "only a conv layer has in, out, kernel and dilation");
        if (conv) {
            requireRange(where, "in", l.in, 1, limits::kMaxWidth);
            requireRange(where, "out", l.out, 1, limits::kMaxWidth);
            requireRange(where, "kernel", l.kernel, 1, limits::kMaxKernel);
            requireRange(where, "dilation", l.dilation, 1, limits::kMaxDilation);
            if (l.in != width)
                fail(where, "in is " + std::to_string(l.in) + " but its input has " + std::to_string(width) +
                                " channels");
            t.history += int64_t(l.kernel - 1) * l.dilation;
            if (t.history > limits::kMaxHistory)
                fail(where, "the network looks back more than " + std::to_string(limits::kMaxHistory) + " frames");
            t.multiplyAdds += int64_t(l.kernel) * l.in * l.out;
            t.parameters += int64_t(l.kernel) * l.in * l.out + l.out;
            if (t.parameters > limits::kMaxParameters)
                fail(where, "the network has more than " + std::to_string(limits::kMaxParameters) + " parameters");
            width = l.out;
        } else if (residual) {
            if (depth + 1 > limits::kMaxDepth)
                fail(where, "residual layers nest deeper than " + std::to_string(limits::kMaxDepth));
            const int bodyOut = check(l.body, width, name, depth + 1, t);
            if (bodyOut != width)
                fail(where, "the body maps " + std::to_string(width) + " channels to " + std::to_string(bodyOut) +
                                "; a residual must keep the width");
        }
    }
    return width;
}

Tally tally(const Spec& s) {
    requireRange("network", "inputs", s.inputs, 1, limits::kMaxWidth);
    requireRange("network", "future", s.future, 0, limits::kMaxFuture);
    Tally t;
    check(s.layers, s.inputs, "", 0, t);
    return t;
}

int outputWidth(const std::vector<Layer>& layers, int width) {
    for (const Layer& l : layers)
        if (l.kind == LayerKind::Conv) width = l.out;
    return width;
}

}  // namespace

void Spec::validate() const { tally(*this); }
int Spec::outputs() const { return outputWidth(layers, inputs); }
int Spec::history() const { return int(tally(*this).history); }
int64_t Spec::multiplyAdds() const { return tally(*this).multiplyAdds; }
int64_t Spec::parameterCount() const { return tally(*this).parameters; }

Spec tcnSpec(int inputs, int channels, int blocks, int outputs, int kernel, int future) {
    if (blocks < 0 || blocks > 14) throw std::invalid_argument("tcnSpec: blocks must be in [0, 14]");
    Spec s;
    s.inputs = inputs;
    s.future = future;
    s.layers.push_back(Layer::conv(inputs, channels));
    for (int i = 0; i < blocks; ++i)
        s.layers.push_back(Layer::residual({Layer::conv(channels, channels, kernel, 1 << i), Layer::relu()}));
    s.layers.push_back(Layer::conv(channels, outputs));
    s.validate();
    return s;
}

Spec mlpSpec(int inputs, int past, int future, const std::vector<int>& hidden, int outputs) {
    if (past < 0) throw std::invalid_argument("mlpSpec: past must be >= 0");
    if (hidden.empty()) throw std::invalid_argument("mlpSpec: needs at least one hidden layer");
    Spec s;
    s.inputs = inputs;
    s.future = future;
    s.layers.push_back(Layer::conv(inputs, hidden[0], past + 1 + future));
    for (size_t i = 1; i < hidden.size(); ++i) {
        s.layers.push_back(Layer::relu());
        s.layers.push_back(Layer::conv(hidden[i - 1], hidden[i]));
    }
    s.layers.push_back(Layer::relu());
    s.layers.push_back(Layer::conv(hidden.back(), outputs));
    s.validate();
    return s;
}

}  // namespace mp::nn

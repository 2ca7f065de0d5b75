#include "learn/torch_net.hpp"

#include <cstring>
#include <functional>
#include <stdexcept>

namespace mp::learn {

namespace F = torch::nn::functional;

TorchNetImpl::TorchNetImpl(const nn::Spec& spec, double dropout) : spec_(spec), dropout_(dropout) {
    spec_.validate();
    std::function<void(const std::vector<nn::Layer>&)> add = [&](const std::vector<nn::Layer>& layers) {
        for (const nn::Layer& l : layers) {
            if (l.kind == nn::LayerKind::Conv) {
                const std::string name = "conv" + std::to_string(convs_.size());
                // A 1x1 conv's dilation changes nothing but which kernel torch runs: dilated
                // convs go to oneDNN, undilated 1x1 ones to BLAS, which on Debian is
                // the netlib reference unless OpenBLAS is installed (5x slower here).
                const int dilation = l.kernel == 1 ? 2 : l.dilation;
                convs_.push_back(register_module(
                    name, torch::nn::Conv1d(torch::nn::Conv1dOptions(l.in, l.out, l.kernel).dilation(dilation))));
            }
            add(l.body);
        }
    };
    add(spec_.layers);
}

torch::Tensor TorchNetImpl::run(const std::vector<nn::Layer>& layers, torch::Tensor x, size_t& conv) {
    for (const nn::Layer& l : layers) {
        switch (l.kind) {
            case nn::LayerKind::Conv:
                // Causal: (k - 1) d zeros on the left, none on the right.
                if (l.kernel > 1) x = F::pad(x, F::PadFuncOptions({int64_t(l.kernel - 1) * l.dilation, 0}));
                x = convs_[conv++]->forward(x);
                break;
            case nn::LayerKind::Relu:
            case nn::LayerKind::Tanh:
                x = l.kind == nn::LayerKind::Relu ? torch::relu(x) : torch::tanh(x);
                if (dropout_ > 0) x = F::dropout(x, F::DropoutFuncOptions().p(dropout_).training(is_training()));
                break;
            case nn::LayerKind::Residual: x = x + run(l.body, x, conv); break;
        }
    }
    return x;
}

torch::Tensor TorchNetImpl::forward(torch::Tensor x) {
    size_t conv = 0;
    return run(spec_.layers, std::move(x), conv);
}

torch::Tensor toTensor(const nn::Frames& x) {
    return torch::from_blob(const_cast<float*>(x.data()), {x.rows(), x.cols()}, torch::kFloat32).clone();
}

nn::Frames toFrames(const torch::Tensor& t) {
    const torch::Tensor c = t.detach().to(torch::kFloat32).contiguous();
    if (c.dim() != 2) throw std::logic_error("toFrames: tensor is not 2-D");
    nn::Frames m(c.size(0), c.size(1));
    std::memcpy(m.data(), c.data_ptr<float>(), sizeof(float) * size_t(m.size()));
    return m;
}

namespace {

void requireOptions(const EncoderOptions& o) {
    if (!(o.dropout >= 0 && o.dropout < 1)) throw std::invalid_argument("Encoder: dropout must be in [0, 1)");
    if (!(o.weightDecay >= 0)) throw std::invalid_argument("Encoder: weightDecay must be >= 0");
    if (o.threads < 1) throw std::invalid_argument("Encoder: threads must be >= 1");
}

TorchNet seededNet(const nn::Spec& spec, const EncoderOptions& o) {
    requireOptions(o);
    at::set_num_threads(o.threads);
    torch::manual_seed(o.seed);
    return TorchNet(spec, o.dropout);
}

}  // namespace

Encoder::Impl::Impl(const nn::Spec& s, const EncoderOptions& o) : spec(s), options(o), net(seededNet(s, o)) {
    std::vector<torch::Tensor> weights, biases;
    for (const auto& c : net->convs()) {
        weights.push_back(c->weight);
        biases.push_back(c->bias);
    }
    std::vector<torch::optim::OptimizerParamGroup> groups;
    groups.emplace_back(weights, std::make_unique<torch::optim::AdamWOptions>(
                                     torch::optim::AdamWOptions(1e-3).weight_decay(o.weightDecay)));
    groups.emplace_back(biases,
                        std::make_unique<torch::optim::AdamWOptions>(torch::optim::AdamWOptions(1e-3).weight_decay(0)));
    optimizer = std::make_unique<torch::optim::AdamW>(std::move(groups));
}

void Encoder::Impl::setLearningRate(double lr) {
    for (auto& g : optimizer->param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
}

Encoder::Encoder(const nn::Spec& spec, const EncoderOptions& options)
    : impl_(std::make_unique<Impl>(spec, options)) {}

Encoder::Encoder(const nn::Network& initial, const EncoderOptions& options) : Encoder(initial.spec(), options) {
    setNetwork(initial);
}

Encoder::~Encoder() = default;
Encoder::Encoder(Encoder&&) noexcept = default;
Encoder& Encoder::operator=(Encoder&&) noexcept = default;

const nn::Spec& Encoder::spec() const { return impl_->spec; }

std::vector<nn::Frames> Encoder::forward(const std::vector<nn::Frames>& inputs, bool withDropout) {
    if (inputs.empty()) throw std::invalid_argument("Encoder forward: no sequences");
    const int D = impl_->spec.inputs, F = impl_->spec.future;
    Eigen::Index longest = 0;
    for (size_t i = 0; i < inputs.size(); ++i) {
        if (inputs[i].cols() != D || inputs[i].rows() == 0 || !inputs[i].allFinite())
            throw std::invalid_argument("Encoder forward: sequence " + std::to_string(i) + " must be T >= 1 x " +
                                        std::to_string(D) + " finite values");
        longest = std::max(longest, inputs[i].rows());
    }
    // [B, L, D]: each sequence, its last frame repeated F times, zeros after
    // (harmless: the net is causal).
    torch::Tensor batch = torch::zeros({int64_t(inputs.size()), longest + F, D});
    impl_->lastLengths.clear();
    for (size_t i = 0; i < inputs.size(); ++i) {
        const torch::Tensor x = toTensor(inputs[i]);
        const int64_t T = x.size(0);
        batch[int64_t(i)].narrow(0, 0, T).copy_(x);
        if (F > 0) batch[int64_t(i)].narrow(0, T, F).copy_(x[T - 1].expand({F, D}));
        impl_->lastLengths.push_back(T);
    }
    impl_->net->train(withDropout);
    impl_->lastPredictions = impl_->net->forward(batch.transpose(1, 2)).transpose(1, 2);
    std::vector<nn::Frames> out;
    for (size_t i = 0; i < inputs.size(); ++i)
        out.push_back(toFrames(impl_->lastPredictions[int64_t(i)].narrow(0, F, impl_->lastLengths[i])));
    return out;
}

void Encoder::backward(const std::vector<nn::Frames>& dPredictions) {
    if (!impl_->lastPredictions.defined()) throw std::logic_error("Encoder backward: no forward to go back through");
    if (dPredictions.size() != impl_->lastLengths.size())
        throw std::invalid_argument("Encoder backward: " + std::to_string(dPredictions.size()) +
                                    " gradients for " + std::to_string(impl_->lastLengths.size()) + " sequences");
    const int F = impl_->spec.future;
    torch::Tensor g = torch::zeros_like(impl_->lastPredictions);
    for (size_t i = 0; i < dPredictions.size(); ++i) {
        if (dPredictions[i].rows() != impl_->lastLengths[i] || dPredictions[i].cols() != g.size(2))
            throw std::invalid_argument("Encoder backward: gradient " + std::to_string(i) +
                                        " does not have its prediction's shape");
        g[int64_t(i)].narrow(0, F, impl_->lastLengths[i]).copy_(toTensor(dPredictions[i]));
    }
    impl_->lastPredictions.backward(g);
    impl_->lastPredictions = torch::Tensor();  // the graph is freed; one backward per forward
}

void Encoder::step(double learningRate) {
    impl_->setLearningRate(learningRate);
    impl_->optimizer->step();
    zeroGradient();
}

void Encoder::zeroGradient() { impl_->optimizer->zero_grad(); }

namespace {

// Every parameter tensor in the flat order: conv by conv, weight then bias.
std::vector<torch::Tensor> flatOrder(const TorchNet& net) {
    std::vector<torch::Tensor> p;
    for (const auto& c : net->convs()) {
        p.push_back(c->weight);
        p.push_back(c->bias);
    }
    return p;
}

}  // namespace

Eigen::VectorXd Encoder::parameters() const {
    Eigen::VectorXd v(impl_->spec.parameterCount());
    Eigen::Index o = 0;
    for (const torch::Tensor& t : flatOrder(impl_->net)) {
        const torch::Tensor c = t.detach().to(torch::kFloat64).contiguous().view(-1);
        v.segment(o, c.numel()) = Eigen::Map<const Eigen::VectorXd>(c.data_ptr<double>(), c.numel());
        o += c.numel();
    }
    return v;
}

void Encoder::setParameters(const Eigen::VectorXd& v) {
    torch::NoGradGuard noGrad;
    Eigen::Index o = 0;
    for (torch::Tensor& t : flatOrder(impl_->net)) {
        if (o + t.numel() > v.size()) throw std::invalid_argument("Encoder setParameters: too few parameters");
        const Eigen::VectorXf part = v.segment(o, t.numel()).cast<float>();
        t.copy_(torch::from_blob(const_cast<float*>(part.data()), t.sizes(), torch::kFloat32));
        o += t.numel();
    }
    if (o != v.size()) throw std::invalid_argument("Encoder setParameters: too many parameters");
}

Eigen::VectorXd Encoder::gradient() const {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(impl_->spec.parameterCount());
    Eigen::Index o = 0;
    for (const torch::Tensor& t : flatOrder(impl_->net)) {
        if (t.grad().defined()) {
            const torch::Tensor c = t.grad().to(torch::kFloat64).contiguous().view(-1);
            v.segment(o, c.numel()) = Eigen::Map<const Eigen::VectorXd>(c.data_ptr<double>(), c.numel());
        }
        o += t.numel();
    }
    return v;
}

nn::Network Encoder::network() const {
    nn::Network out(impl_->spec);
    for (int i = 0; i < out.convCount(); ++i) {
        const nn::Layer& l = out.convLayer(i);
        const auto& c = impl_->net->convs()[size_t(i)];
        const torch::Tensor w = c->weight.detach().contiguous();  // [out, in, k]
        const auto a = w.accessor<float, 3>();
        nn::ConvWeights& cw = out.conv(i);
        for (int o = 0; o < l.out; ++o)
            for (int ch = 0; ch < l.in; ++ch)
                for (int j = 0; j < l.kernel; ++j) cw.weights(o, j * l.in + ch) = a[o][ch][j];
        cw.bias = toFrames(c->bias.detach().view({-1, 1})).col(0);
    }
    return out;
}

void Encoder::setNetwork(const nn::Network& network) {
    if (network.spec() != impl_->spec) throw std::invalid_argument("Encoder setNetwork: the network has another spec");
    torch::NoGradGuard noGrad;
    for (int i = 0; i < network.convCount(); ++i) {
        const nn::Layer& l = network.convLayer(i);
        const auto& c = impl_->net->convs()[size_t(i)];
        torch::Tensor w = torch::empty({l.out, l.in, l.kernel});
        auto a = w.accessor<float, 3>();
        for (int o = 0; o < l.out; ++o)
            for (int ch = 0; ch < l.in; ++ch)
                for (int j = 0; j < l.kernel; ++j) a[o][ch][j] = network.conv(i).weights(o, j * l.in + ch);
        c->weight.copy_(w);
        const Eigen::VectorXf& b = network.conv(i).bias;
        c->bias.copy_(torch::from_blob(const_cast<float*>(b.data()), {l.out}, torch::kFloat32));
    }
}

}  // namespace mp::learn

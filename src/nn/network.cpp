#include "nn/network.hpp"

#include <stdexcept>

namespace mp::nn {

Network::Network(Spec spec) : spec_(std::move(spec)) {
    spec_.validate();
    outputs_ = spec_.outputs();
    multiplyAdds_ = spec_.multiplyAdds();
    parameterCount_ = spec_.parameterCount();
    compile(spec_.layers);
}

void Network::compile(const std::vector<Layer>& layers) {
    for (const Layer& l : layers) {
        switch (l.kind) {
            case LayerKind::Conv:
                steps_.push_back({Step::Op::Conv, int(convs_.size())});
                convLayers_.push_back(l);
                convs_.push_back({Eigen::MatrixXf::Zero(l.out, l.kernel * l.in), Eigen::VectorXf::Zero(l.out)});
                break;
            case LayerKind::Relu: steps_.push_back({Step::Op::Relu, 0}); break;
            case LayerKind::Tanh: steps_.push_back({Step::Op::Tanh, 0}); break;
            case LayerKind::Residual: {
                const int slot = slots_++;
                steps_.push_back({Step::Op::Save, slot});
                compile(l.body);
                steps_.push_back({Step::Op::Add, slot});
                break;
            }
        }
    }
}

Frames Network::forward(const Eigen::Ref<const Frames>& x) const {
    if (x.cols() != inputs())
        throw std::invalid_argument("nn forward: input has " + std::to_string(x.cols()) + " channels, expected " +
                                    std::to_string(inputs()));
    if (x.rows() == 0) throw std::invalid_argument("nn forward: no frames");
    const int F = future();
    const Eigen::Index T = x.rows() + F;
    Frames h(T, x.cols());
    h.topRows(x.rows()) = x;
    h.bottomRows(F) = x.bottomRows(1).replicate(F, 1);
    std::vector<Frames> saved(static_cast<size_t>(slots_));
    Frames y;
    for (const Step& s : steps_) {
        switch (s.op) {
            case Step::Op::Conv: {
                // One product per tap, accumulated: tap j of output frame n reads
                // frame n - back, so frames before the first (zeros) add nothing.
                const Layer& l = convLayers_[size_t(s.index)];
                const ConvWeights& w = convs_[size_t(s.index)];
                y.resize(T, l.out);
                y.rowwise() = w.bias.transpose();
                for (int j = 0; j < l.kernel; ++j) {
                    const Eigen::Index back = Eigen::Index(l.kernel - 1 - j) * l.dilation;
                    if (back < T)
                        y.bottomRows(T - back).noalias() +=
                            h.topRows(T - back) * w.weights.middleCols(Eigen::Index(j) * l.in, l.in).transpose();
                }
                h.swap(y);
                break;
            }
            case Step::Op::Relu: h = h.cwiseMax(0.f); break;
            case Step::Op::Tanh: h = h.array().tanh().matrix(); break;
            case Step::Op::Save: saved[size_t(s.index)] = h; break;
            case Step::Op::Add: h += saved[size_t(s.index)]; break;
        }
    }
    return h.bottomRows(x.rows());
}

}  // namespace mp::nn

#include "nn/streaming.hpp"

#include <stdexcept>

namespace mp::nn {

StreamingNetwork::StreamingNetwork(const Network& net)
    : net_(net), saved_(size_t(net.residualSlots())), input_(net.inputs()), last_(net.inputs()) {
    if (net.convCount() == 0) throw std::invalid_argument("StreamingNetwork: the network has no layers");
    int width = net.inputs();
    for (const Step& s : net.steps()) {
        if (s.op == Step::Op::Save) saved_[size_t(s.index)].resize(width);
        if (s.op != Step::Op::Conv) continue;
        const Layer& l = net.convLayer(s.index);
        ConvState c;
        if (l.kernel > 1) {
            c.ring = Frames::Zero((l.kernel - 1) * l.dilation + 1, l.in);
            c.taps.resize(Eigen::Index(l.kernel) * l.in);
        }
        c.out.resize(l.out);
        convs_.push_back(std::move(c));
        width = l.out;
    }
}

void StreamingNetwork::reset() {
    for (ConvState& c : convs_) c.ring.setZero();
    pushed_ = emitted_ = ends_ = 0;
}

// One frame through every step; frame number pushed_ + ends_ of the stream.
const Eigen::VectorXf& StreamingNetwork::run(const float* in) {
    const long frame = pushed_ + ends_;
    input_ = Eigen::Map<const Eigen::VectorXf>(in, net_.inputs());
    Eigen::VectorXf* cur = &input_;
    for (const Step& s : net_.steps()) {
        switch (s.op) {
            case Step::Op::Conv: {
                const Layer& l = net_.convLayer(s.index);
                const ConvWeights& w = net_.conv(s.index);
                ConvState& c = convs_[size_t(s.index)];
                if (l.kernel == 1) {
                    c.out.noalias() = w.weights * *cur;
                } else {
                    const long rows = c.ring.rows();
                    c.ring.row(frame % rows) = cur->transpose();
                    // Rows of frames before the first are still zero: the left padding.
                    for (int j = 0; j < l.kernel; ++j) {
                        const long back = long(l.kernel - 1 - j) * l.dilation;
                        c.taps.segment(Eigen::Index(j) * l.in, l.in) =
                            c.ring.row(((frame - back) % rows + rows) % rows).transpose();
                    }
                    c.out.noalias() = w.weights * c.taps;
                }
                c.out += w.bias;
                cur = &c.out;
                break;
            }
            case Step::Op::Relu: *cur = cur->cwiseMax(0.f); break;
            case Step::Op::Tanh: *cur = cur->array().tanh().matrix(); break;
            case Step::Op::Save: saved_[size_t(s.index)] = *cur; break;
            case Step::Op::Add: *cur += saved_[size_t(s.index)]; break;
        }
    }
    return *cur;
}

bool StreamingNetwork::push(const float* in, float* out) {
    if (ends_ > 0) throw std::logic_error("StreamingNetwork: push after flush (reset() starts a new stream)");
    last_ = Eigen::Map<const Eigen::VectorXf>(in, net_.inputs());
    const Eigen::VectorXf& y = run(in);
    ++pushed_;
    if (pushed_ <= net_.future()) return false;
    Eigen::Map<Eigen::VectorXf>(out, net_.outputs()) = y;
    ++emitted_;
    return true;
}

bool StreamingNetwork::flush(float* out) {
    if (emitted_ == pushed_) return false;
    // Output frame `emitted_` needs input frame emitted_ + future: repeat the last.
    const Eigen::VectorXf* y = nullptr;
    do {
        y = &run(last_.data());
        ++ends_;
    } while (pushed_ + ends_ <= net_.future());
    Eigen::Map<Eigen::VectorXf>(out, net_.outputs()) = *y;
    ++emitted_;
    return true;
}

}  // namespace mp::nn

#include "gp/mlp.hpp"

#include <cmath>
#include <stdexcept>

#include "common/random.hpp"
#include "io/checked.hpp"

namespace mp::gp {

Mlp::Mlp(int inputs, int hidden, int outputs)
    : W1(Eigen::MatrixXd::Zero(inputs, hidden)),
      W2(Eigen::MatrixXd::Zero(hidden, outputs)),
      b1(Eigen::RowVectorXd::Zero(hidden)),
      b2(Eigen::RowVectorXd::Zero(outputs)) {
    if (inputs <= 0 || hidden <= 0 || outputs <= 0) throw std::invalid_argument("Mlp: all sizes must be positive");
}

void Mlp::initRandom(uint64_t seed) {
    Rng rng(seed);
    const double s1 = 1.0 / std::sqrt(inputs() + 1.0), s2 = 1.0 / std::sqrt(hidden() + 1.0);
    for (Eigen::Index i = 0; i < W1.size(); ++i) W1.data()[i] = s1 * rng.normal();
    for (Eigen::Index i = 0; i < b1.size(); ++i) b1[i] = s1 * rng.normal();
    for (Eigen::Index i = 0; i < W2.size(); ++i) W2.data()[i] = s2 * rng.normal();
    for (Eigen::Index i = 0; i < b2.size(); ++i) b2[i] = s2 * rng.normal();
}

int Mlp::numParams() const { return static_cast<int>(W1.size() + b1.size() + W2.size() + b2.size()); }

Eigen::VectorXd Mlp::params() const {
    Eigen::VectorXd p(numParams());
    p << Eigen::Map<const Eigen::VectorXd>(W1.data(), W1.size()), b1.transpose(),
        Eigen::Map<const Eigen::VectorXd>(W2.data(), W2.size()), b2.transpose();
    return p;
}

void Mlp::setParams(const Eigen::VectorXd& p) {
    if (p.size() != numParams()) throw std::invalid_argument("Mlp::setParams: wrong number of parameters");
    Eigen::Index o = 0;
    auto take = [&](double* dst, Eigen::Index n) {
        Eigen::Map<Eigen::VectorXd>(dst, n) = p.segment(o, n);
        o += n;
    };
    take(W1.data(), W1.size());
    take(b1.data(), b1.size());
    take(W2.data(), W2.size());
    take(b2.data(), b2.size());
}

double Mlp::weightSquaredNorm() const { return W1.squaredNorm() + W2.squaredNorm(); }

void Mlp::addWeightDecayGrad(double decay, Eigen::Ref<Eigen::VectorXd> dParams) const {
    const Eigen::Index o2 = W1.size() + b1.size();
    dParams.head(W1.size()) += decay * Eigen::Map<const Eigen::VectorXd>(W1.data(), W1.size());
    dParams.segment(o2, W2.size()) += decay * Eigen::Map<const Eigen::VectorXd>(W2.data(), W2.size());
}

Eigen::MatrixXd Mlp::forward(const Eigen::MatrixXd& U) const {
    if (U.cols() != inputs())
        throw std::invalid_argument("Mlp: input has " + std::to_string(U.cols()) + " columns, expected " +
                                    std::to_string(inputs()));
    const Eigen::MatrixXd H = ((U * W1).rowwise() + b1).array().tanh().matrix();
    return (H * W2).rowwise() + b2;
}

void Mlp::backward(const Eigen::MatrixXd& U, const Eigen::MatrixXd& dX, Eigen::Ref<Eigen::VectorXd> dParams) const {
    if (dParams.size() != numParams()) throw std::invalid_argument("Mlp::backward: gradient has the wrong size");
    const Eigen::MatrixXd H = ((U * W1).rowwise() + b1).array().tanh().matrix();
    const Eigen::MatrixXd dA = ((dX * W2.transpose()).array() * (1.0 - H.array().square())).matrix();
    const Eigen::MatrixXd dW1 = U.transpose() * dA, dW2 = H.transpose() * dX;
    Eigen::Index o = 0;
    dParams.segment(o, dW1.size()) += Eigen::Map<const Eigen::VectorXd>(dW1.data(), dW1.size());
    o += dW1.size();
    dParams.segment(o, b1.size()) += dA.colwise().sum().transpose();
    o += b1.size();
    dParams.segment(o, dW2.size()) += Eigen::Map<const Eigen::VectorXd>(dW2.data(), dW2.size());
    o += dW2.size();
    dParams.segment(o, b2.size()) += dX.colwise().sum().transpose();
}

void Mlp::forwardOne(const ConstRowRef& u, RowRef hidden,
                     RowRef x) const {
    hidden.noalias() = u * W1;
    hidden = (hidden + b1).array().tanh().matrix();
    x.noalias() = hidden * W2;
    x += b2;
}

void Mlp::save(io::Container& c, const std::string& prefix) const {
    c.putMatrix(prefix + "w1", W1.cast<float>());
    c.putVector(prefix + "b1", b1.transpose().cast<float>());
    c.putMatrix(prefix + "w2", W2.cast<float>());
    c.putVector(prefix + "b2", b2.transpose().cast<float>());
}

Mlp Mlp::load(const io::Container& c, const std::string& prefix) {
    const io::Fields f(c, prefix);
    const Eigen::MatrixXf w1 = f.matrix("w1", io::Extent::between(1, kMaxUnits), io::Extent::between(1, kMaxUnits));
    const Eigen::VectorXf b1 = f.vector("b1", io::Extent::exactly(w1.cols(), "the columns of 'w1'"));
    const Eigen::MatrixXf w2 =
        f.matrix("w2", io::Extent::exactly(w1.cols(), "the columns of 'w1'"), io::Extent::between(1, kMaxUnits));
    const Eigen::VectorXf b2 = f.vector("b2", io::Extent::exactly(w2.cols(), "the columns of 'w2'"));
    Mlp m;
    m.W1 = w1.cast<double>();
    m.b1 = b1.cast<double>().transpose();
    m.W2 = w2.cast<double>();
    m.b2 = b2.cast<double>().transpose();
    return m;
}

Eigen::MatrixXd contextWindows(const Eigen::MatrixXd& frames, int past, int future) {
    if (past < 0 || future < 0) throw std::invalid_argument("contextWindows: past and future must be >= 0");
    const Eigen::Index T = frames.rows(), D = frames.cols();
    const int width = past + 1 + future;
    Eigen::MatrixXd out(T, D * width);
    for (Eigen::Index t = 0; t < T; ++t)
        for (int k = 0; k < width; ++k) {
            const Eigen::Index s = std::min<Eigen::Index>(std::max<Eigen::Index>(t - past + k, 0), T - 1);
            out.block(t, k * D, 1, D) = frames.row(s);
        }
    return out;
}

}  // namespace mp::gp

#pragma once
// The back-constraint of the SGPLVM: a one-hidden-layer perceptron
//   x = tanh(u W1 + b1) W2 + b2
// from a short window u of neighbouring (normalised) audio frames to the latent
// point, so the training optimises W instead of free latent points.
#include <cstdint>
#include <string>

#include "gp/types.hpp"

namespace mp::io {
class Container;
}

namespace mp::gp {

class Mlp {
public:
    static constexpr int kMaxUnits = 1 << 14;  // inputs, hidden units or outputs of a loaded MLP
    Mlp() = default;
    Mlp(int inputs, int hidden, int outputs);

    int inputs() const { return static_cast<int>(W1.rows()); }
    int hidden() const { return static_cast<int>(W1.cols()); }
    int outputs() const { return static_cast<int>(W2.cols()); }

    // Weights ~ N(0, 1/(fan-in + 1)) from a seeded generator (Netlab's scaling).
    void initRandom(uint64_t seed);
    int numParams() const;
    Eigen::VectorXd params() const;  // [W1, b1, W2, b2], column-major
    void setParams(const Eigen::VectorXd& p);
    // Squared norm of the weights (biases excluded), for weight decay, and its gradient.
    double weightSquaredNorm() const;
    void addWeightDecayGrad(double decay, Eigen::Ref<Eigen::VectorXd> dParams) const;

    Eigen::MatrixXd forward(const Eigen::MatrixXd& U) const;  // rows are inputs
    // dParams += dL/dW given dX = dL/dX for the rows of U.
    void backward(const Eigen::MatrixXd& U, const Eigen::MatrixXd& dX, Eigen::Ref<Eigen::VectorXd> dParams) const;
    // One input, allocation-free: `hidden` is scratch of size hidden().
    void forwardOne(const ConstRowRef& u, RowRef hidden,
                    RowRef x) const;

    void save(io::Container& c, const std::string& prefix) const;
    static Mlp load(const io::Container& c, const std::string& prefix);

    Eigen::MatrixXd W1, W2;
    Eigen::RowVectorXd b1, b2;
};

// Row t = [y_{t-past}, ..., y_t, ..., y_{t+future}] of one sequence (frames
// beyond its ends repeat the first/last frame), oldest first.
Eigen::MatrixXd contextWindows(const Eigen::MatrixXd& frames, int past, int future);

}  // namespace mp::gp

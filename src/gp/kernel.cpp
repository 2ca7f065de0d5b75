#include "gp/kernel.hpp"

#include <cmath>
#include <stdexcept>

#include "io/checked.hpp"

namespace mp::gp {

namespace {
const char* termName(KernelTermType t) {
    switch (t) {
        case KernelTermType::Rbf: return "rbf";
        case KernelTermType::Linear: return "linear";
        case KernelTermType::Bias: return "bias";
        case KernelTermType::White: return "white";
    }
    return "?";
}

void requirePositive(double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v))
        throw std::invalid_argument(std::string("Kernel: ") + what + " must be positive and finite");
}
}  // namespace

void Kernel::checkDim(int inputDim) {
    if (inputDim <= 0 || inputDim > kMaxInputDim)
        throw std::invalid_argument("Kernel: input dimension must be in 1.." + std::to_string(kMaxInputDim));
    if (inputDim_ != 0 && inputDim_ != inputDim)
        throw std::invalid_argument("Kernel: terms disagree on the input dimension");
    inputDim_ = inputDim;
}

void Kernel::checkInputs(const Mat& A, const char* what) const {
    if (inputDim_ != 0 && A.cols() != inputDim_)
        throw std::invalid_argument(std::string("Kernel: ") + what + " has " + std::to_string(A.cols()) +
                                    " columns, kernel input dimension is " + std::to_string(inputDim_));
}

Kernel& Kernel::addRbf(int inputDim, bool ard, double variance, double inverseWidth) {
    checkDim(inputDim);
    requirePositive(variance, "RBF variance");
    requirePositive(inverseWidth, "RBF inverse width");
    Vec logp = Vec::Constant(1 + (ard ? inputDim : 1), std::log(inverseWidth));
    logp[0] = std::log(variance);
    terms_.push_back(makeTerm(KernelTermType::Rbf, ard, logp));
    return *this;
}

Kernel& Kernel::addLinear(int inputDim, bool ard, double variance) {
    checkDim(inputDim);
    requirePositive(variance, "linear variance");
    terms_.push_back(makeTerm(KernelTermType::Linear, ard, Vec::Constant(ard ? inputDim : 1, std::log(variance))));
    return *this;
}

Kernel& Kernel::addBias(double variance) {
    requirePositive(variance, "bias variance");
    terms_.push_back(makeTerm(KernelTermType::Bias, false, Vec::Constant(1, std::log(variance))));
    return *this;
}

Kernel& Kernel::addWhite(double variance) {
    requirePositive(variance, "white variance");
    terms_.push_back(makeTerm(KernelTermType::White, false, Vec::Constant(1, std::log(variance))));
    return *this;
}

Kernel::Term Kernel::makeTerm(KernelTermType type, bool ard, Vec logp) {
    Term t{type, ard, logp, logp.array().exp()};
    return t;
}

int Kernel::numParams() const {
    int n = 0;
    for (const Term& t : terms_) n += static_cast<int>(t.logp.size());
    return n;
}

Vec Kernel::params() const {
    Vec p(numParams());
    int o = 0;
    for (const Term& t : terms_) {
        p.segment(o, t.logp.size()) = t.logp;
        o += static_cast<int>(t.logp.size());
    }
    return p;
}

void Kernel::setParams(const Vec& logParams) {
    if (logParams.size() != numParams())
        throw std::invalid_argument("Kernel::setParams: expected " + std::to_string(numParams()) + " values, got " +
                                    std::to_string(logParams.size()));
    int o = 0;
    for (Term& t : terms_) {
        t.logp = logParams.segment(o, t.logp.size());
        t.value = t.logp.array().exp();
        o += static_cast<int>(t.logp.size());
    }
}

std::vector<std::string> Kernel::paramNames() const {
    std::vector<std::string> names;
    for (size_t i = 0; i < terms_.size(); ++i) {
        const Term& t = terms_[i];
        const std::string base = std::string(termName(t.type)) + std::to_string(i);
        for (int j = 0; j < t.logp.size(); ++j) {
            const bool isVariance = t.type != KernelTermType::Rbf || j == 0;
            names.push_back(base + (isVariance ? ".log_variance" : ".log_inverse_width") +
                            (t.logp.size() > 1 ? "[" + std::to_string(j) + "]" : ""));
        }
    }
    return names;
}

// Per-input-dimension values exp(logp[first..]) broadcast to `dim` when not ARD.
Vec Kernel::perDim(const Term& t, int first, int dim) {
    if (t.ard) return t.logp.segment(first, dim).array().exp();
    return Vec::Constant(dim, std::exp(t.logp[first]));
}

Mat Kernel::rbf(const Term& t, const Mat& A, const Mat& B) const {
    const Vec w = perDim(t, 1, inputDim_);
    const Mat As = A * w.cwiseSqrt().asDiagonal();
    const Mat Bs = B * w.cwiseSqrt().asDiagonal();
    // Norms evaluated once: as lazy expressions they would be recomputed per entry.
    const Vec an = As.rowwise().squaredNorm(), bn = Bs.rowwise().squaredNorm();
    Mat d2 = (-2.0 * As) * Bs.transpose();
    d2.colwise() += an;
    d2.rowwise() += bn.transpose();
    return (std::exp(t.logp[0]) * (-0.5 * d2.cwiseMax(0.0)).array().exp()).matrix();
}

Mat Kernel::cross(const Mat& A, const Mat& B) const {
    checkInputs(A, "first argument");
    checkInputs(B, "second argument");
    Mat K = Mat::Zero(A.rows(), B.rows());
    for (const Term& t : terms_) {
        switch (t.type) {
            case KernelTermType::Rbf: K += rbf(t, A, B); break;
            case KernelTermType::Linear: K += A * perDim(t, 0, inputDim_).asDiagonal() * B.transpose(); break;
            case KernelTermType::Bias: K.array() += std::exp(t.logp[0]); break;
            case KernelTermType::White: break;
        }
    }
    return K;
}

Mat Kernel::sym(const Mat& A) const {
    Mat K = cross(A, A);
    for (const Term& t : terms_)
        if (t.type == KernelTermType::White) K.diagonal().array() += std::exp(t.logp[0]);
    return K;
}

Vec Kernel::diag(const Mat& A) const {
    checkInputs(A, "argument");
    Vec d = Vec::Zero(A.rows());
    for (const Term& t : terms_) {
        if (t.type == KernelTermType::Linear)
            d += A.array().square().matrix() * perDim(t, 0, inputDim_);
        else
            d.array() += std::exp(t.logp[0]);
    }
    return d;
}

double Kernel::diagAt(const ConstRowRef& a) const {
    double d = 0.0;
    for (const Term& t : terms_) {
        if (t.type != KernelTermType::Linear) {
            d += t.value[0];
        } else {
            for (int k = 0; k < inputDim_; ++k) d += t.at(k) * a[k] * a[k];
        }
    }
    return d;
}

void Kernel::crossRow(const ConstRowRef& a, const Mat& B,
                      RowRef k) const {
    const Eigen::Index M = B.rows();
    k.setZero();
    for (const Term& t : terms_) {
        const int off = t.type == KernelTermType::Rbf ? 1 : 0;  // first per-dimension value
        for (Eigen::Index j = 0; j < M; ++j) {
            switch (t.type) {
                case KernelTermType::Rbf: {
                    double d2 = 0.0;
                    for (int c = 0; c < inputDim_; ++c) {
                        const double diff = a[c] - B(j, c);
                        d2 += t.value[t.ard ? off + c : off] * diff * diff;
                    }
                    k[j] += t.value[0] * std::exp(-0.5 * d2);
                    break;
                }
                case KernelTermType::Linear:
                    for (int c = 0; c < inputDim_; ++c) k[j] += t.at(c) * a[c] * B(j, c);
                    break;
                case KernelTermType::Bias: k[j] += t.value[0]; break;
                case KernelTermType::White: break;
            }
        }
    }
}

void Kernel::crossRowGrad(const ConstRowRef& a, const Mat& B,
                          const ConstRowRef& g, double gDiag,
                          RowRef da, RowRef scratch) const {
    const Eigen::Index M = B.rows();
    for (const Term& t : terms_) {
        if (t.type == KernelTermType::Rbf) {
            // d/da k_j = -k_j W (a - b_j); scratch_j = g_j k_j.
            for (Eigen::Index j = 0; j < M; ++j) {
                double d2 = 0.0;
                for (int c = 0; c < inputDim_; ++c) {
                    const double diff = a[c] - B(j, c);
                    d2 += t.value[t.ard ? 1 + c : 1] * diff * diff;
                }
                scratch[j] = g[j] * t.value[0] * std::exp(-0.5 * d2);
            }
            for (int c = 0; c < inputDim_; ++c) {
                double s = 0.0;
                for (Eigen::Index j = 0; j < M; ++j) s += scratch[j] * (a[c] - B(j, c));
                da[c] -= t.value[t.ard ? 1 + c : 1] * s;
            }
        } else if (t.type == KernelTermType::Linear) {
            for (int c = 0; c < inputDim_; ++c) {
                double s = 0.0;
                for (Eigen::Index j = 0; j < M; ++j) s += g[j] * B(j, c);
                da[c] += t.at(c) * (s + 2.0 * gDiag * a[c]);
            }
        }
    }
}

void Kernel::crossGrad(const Mat& A, const Mat& B, const Mat& G, Vec* dParams, Mat* dA, Mat* dB) const {
    checkInputs(A, "first argument");
    checkInputs(B, "second argument");
    if (G.rows() != A.rows() || G.cols() != B.rows())
        throw std::invalid_argument("Kernel::crossGrad: dL/dK has the wrong shape");
    int o = 0;
    for (const Term& t : terms_) {
        const int np = static_cast<int>(t.logp.size());
        switch (t.type) {
            case KernelTermType::Rbf: {
                // P = G o K; with d_ij = sum_k w_k (a_ik - b_jk)^2 and K = s exp(-d/2):
                // dL/dA = -(rowsum(P) o A - P B) W,  dL/dB = -(colsum(P) o B - P^T A) W.
                const Vec w = perDim(t, 1, inputDim_);
                const Mat P = G.cwiseProduct(rbf(t, A, B));
                const Vec r = P.rowwise().sum();
                const Vec c = P.colwise().sum().transpose();
                const Mat PB = P * B;
                if (dParams) {
                    (*dParams)[o] += P.sum();
                    // sum_ij P_ij (a_ik - b_jk)^2 per dimension k.
                    const Vec s = (A.array().square().colwise() * r.array()).colwise().sum().transpose() +
                                  (B.array().square().colwise() * c.array()).colwise().sum().transpose() -
                                  2.0 * (A.array() * PB.array()).colwise().sum().transpose();
                    const Vec dw = -0.5 * w.cwiseProduct(s);
                    if (t.ard)
                        dParams->segment(o + 1, inputDim_) += dw;
                    else
                        (*dParams)[o + 1] += dw.sum();
                }
                if (dA) *dA -= (A.array().colwise() * r.array() - PB.array()).matrix() * w.asDiagonal();
                if (dB) *dB -= (B.array().colwise() * c.array()).matrix() * w.asDiagonal() -
                               P.transpose() * A * w.asDiagonal();
                break;
            }
            case KernelTermType::Linear: {
                const Vec v = perDim(t, 0, inputDim_);
                const Mat GB = G * B;
                if (dParams) {
                    const Vec dv = v.cwiseProduct((A.array() * GB.array()).colwise().sum().transpose().matrix());
                    if (t.ard)
                        dParams->segment(o, inputDim_) += dv;
                    else
                        (*dParams)[o] += dv.sum();
                }
                if (dA) *dA += GB * v.asDiagonal();
                if (dB) *dB += G.transpose() * A * v.asDiagonal();
                break;
            }
            case KernelTermType::Bias:
                if (dParams) (*dParams)[o] += std::exp(t.logp[0]) * G.sum();
                break;
            case KernelTermType::White: break;
        }
        o += np;
    }
}

void Kernel::symGrad(const Mat& A, const Mat& G, Vec* dParams, Mat* dA) const {
    // K(A, A): both arguments move with A, so the two input gradients add.
    crossGrad(A, A, G, dParams, dA, dA);
    if (!dParams) return;
    int o = 0;
    for (const Term& t : terms_) {
        if (t.type == KernelTermType::White) (*dParams)[o] += std::exp(t.logp[0]) * G.trace();
        o += static_cast<int>(t.logp.size());
    }
}

void Kernel::diagGrad(const Mat& A, const Vec& g, Vec* dParams, Mat* dA) const {
    checkInputs(A, "argument");
    int o = 0;
    for (const Term& t : terms_) {
        if (t.type == KernelTermType::Linear) {
            const Vec v = perDim(t, 0, inputDim_);
            if (dParams) {
                const Vec dv = v.cwiseProduct(A.array().square().matrix().transpose() * g);
                if (t.ard)
                    dParams->segment(o, inputDim_) += dv;
                else
                    (*dParams)[o] += dv.sum();
            }
            if (dA) *dA += 2.0 * (A.array().colwise() * g.array()).matrix() * v.asDiagonal();
        } else if (dParams) {
            (*dParams)[o] += std::exp(t.logp[0]) * g.sum();
        }
        o += static_cast<int>(t.logp.size());
    }
}

void Kernel::save(io::Container& c, const std::string& prefix) const {
    std::vector<int32_t> types, ard;
    for (const Term& t : terms_) {
        types.push_back(static_cast<int32_t>(t.type));
        ard.push_back(t.ard ? 1 : 0);
    }
    c.putInts(prefix + "types", types);
    c.putInts(prefix + "ard", ard);
    c.putInts(prefix + "input_dim", {inputDim_});
    c.putVector(prefix + "log_params", params().cast<float>());
}

Kernel Kernel::load(const io::Container& c, const std::string& prefix) {
    const io::Fields f(c, prefix);
    const std::vector<int32_t> types = f.ints("types", io::Extent::between(1, kMaxTerms), {}, 0, 3);
    const std::vector<int32_t> ard = f.ints("ard", io::Extent::exactly(int64_t(types.size()), "one per term of 'types'"), {}, 0, 1);
    const int dim = int(f.intScalar("input_dim", 1, kMaxInputDim));
    // The parameter count follows from the terms; checked before any is built.
    int64_t expected = 0;
    for (size_t i = 0; i < types.size(); ++i) {
        const auto type = static_cast<KernelTermType>(types[i]);
        expected += type == KernelTermType::Rbf      ? 1 + (ard[i] ? dim : 1)
                    : type == KernelTermType::Linear ? (ard[i] ? dim : 1)
                                                     : 1;
    }
    const Eigen::VectorXf p = f.vector("log_params", io::Extent::exactly(expected, "from 'types', 'ard' and 'input_dim'"));
    for (Eigen::Index i = 0; i < p.size(); ++i)
        if (std::abs(p[i]) > kMaxLogParam)
            f.fail("log_params", "element " + std::to_string(i) + " is " + std::to_string(p[i]) + ", outside -" +
                                     std::to_string(int(kMaxLogParam)) + ".." + std::to_string(int(kMaxLogParam)));
    Kernel k;
    for (size_t i = 0; i < types.size(); ++i) {
        switch (static_cast<KernelTermType>(types[i])) {
            case KernelTermType::Rbf: k.addRbf(dim, ard[i] != 0); break;
            case KernelTermType::Linear: k.addLinear(dim, ard[i] != 0); break;
            case KernelTermType::Bias: k.addBias(1.0); break;
            case KernelTermType::White: k.addWhite(1.0); break;
        }
    }
    k.setParams(p.cast<double>());
    return k;
}

}  // namespace mp::gp

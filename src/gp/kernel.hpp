#pragma once
// Covariance functions for the GPs of the shared GP-LVM: a sum of RBF (ARD),
// linear (ARD optional), bias and white-noise terms. Hyperparameters live in
// log space so that unconstrained optimisers keep them positive.
//
// Gradients are "reverse mode": callers pass G = dL/dK for some scalar L and
// the kernel accumulates dL/d(log params) and dL/d(inputs). The batch forms
// use only matrix products (O(N M q) for K(X, Xu)); the single-point forms
// (crossRow*) are plain loops that allocate nothing, for per-frame synthesis.
#include <string>
#include <vector>

#include "gp/types.hpp"

namespace mp::io {
class Container;
}

namespace mp::gp {


enum class KernelTermType { Rbf, Linear, Bias, White };

class Kernel {
public:
    // Bounds on what a kernel may be (a loaded file is held to them).
    static constexpr int kMaxInputDim = 1024;
    static constexpr int kMaxTerms = 16;
    static constexpr double kMaxLogParam = 40.0;  // |log hyperparameter|: exp(40) ~ 2e17

    // Builders (inputDim must agree across terms). Variances and inverse
    // squared widths are given in natural units; stored as logs.
    Kernel& addRbf(int inputDim, bool ard, double variance = 1.0, double inverseWidth = 1.0);
    Kernel& addLinear(int inputDim, bool ard, double variance = 1.0);
    Kernel& addBias(double variance);
    Kernel& addWhite(double variance);

    int inputDim() const { return inputDim_; }
    int numTerms() const { return static_cast<int>(terms_.size()); }
    KernelTermType termType(int i) const { return terms_.at(i).type; }
    int numParams() const;
    Vec params() const;                // log hyperparameters, term by term
    void setParams(const Vec& logParams);
    std::vector<std::string> paramNames() const;

    // K(A, B) without the white term (it only acts on coincident points).
    Mat cross(const Mat& A, const Mat& B) const;
    // K(A, A) including the white term on the diagonal.
    Mat sym(const Mat& A) const;
    // diag K(A, A) including white.
    Vec diag(const Mat& A) const;
    // k(a, a) for one point (allocation-free).
    double diagAt(const ConstRowRef& a) const;

    // Single-point forms for prediction, allocation-free: k = k(a, B) without
    // white; da += d/da [sum_j g_j k(a, b_j) + gDiag k(a, a)] (scratch: B.rows()).
    void crossRow(const ConstRowRef& a, const Mat& B, RowRef k) const;
    void crossRowGrad(const ConstRowRef& a, const Mat& B,
                      const ConstRowRef& g, double gDiag, RowRef da,
                      RowRef scratch) const;

    // Accumulate (+=) the gradient of L given G = dL/dK(A, B). Null outputs are skipped.
    void crossGrad(const Mat& A, const Mat& B, const Mat& G, Vec* dParams, Mat* dA, Mat* dB) const;
    // Same for K = sym(A); G need not be symmetric (entries treated independently).
    void symGrad(const Mat& A, const Mat& G, Vec* dParams, Mat* dA) const;
    // Same for the diagonal, g = dL/d diag(K).
    void diagGrad(const Mat& A, const Vec& g, Vec* dParams, Mat* dA) const;

    void save(io::Container& c, const std::string& prefix) const;
    static Kernel load(const io::Container& c, const std::string& prefix);

private:
    struct Term {
        KernelTermType type;
        bool ard = false;
        Vec logp;  // Rbf: [variance, inverse widths...]; Linear: [variances...]; Bias/White: [variance]
        Vec value; // exp(logp), kept in step for the per-point loops
        double at(int k) const { return value[ard ? k : 0]; }  // linear term: variance of dimension k
    };
    static Term makeTerm(KernelTermType type, bool ard, Vec logp);
    void checkDim(int inputDim);
    void checkInputs(const Mat& A, const char* what) const;
    static Vec perDim(const Term& t, int first, int dim);
    Mat rbf(const Term& t, const Mat& A, const Mat& B) const;

    std::vector<Term> terms_;
    int inputDim_ = 0;
};

}  // namespace mp::gp

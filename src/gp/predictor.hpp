#pragma once
// GP prediction at single test points for synthesis: mean k(x, S) alpha +
// offset and variance k(x, x) - k(x, S) C k(S, x) + 1/beta, from precomputed
// vectors (S = inducing points when trained sparse, so a mean costs
// O(M (q + D)) and a variance O(M^2)), and the predictive log density
// log N(y | mean(x), var(x) I) with its gradient. Allocation-free given a
// workspace.
#include <string>

#include "gp/gp_likelihood.hpp"

namespace mp::io {
class Container;
}

namespace mp::gp {

struct GpPredictor {
    // Bounds on a loaded predictor: support points (var_mat is M x M) and outputs.
    static constexpr int kMaxSupport = 4096;
    static constexpr int kMaxOutputDim = 4096;
    Kernel kernel;
    Mat support;                 // S, M x q
    Mat alpha;                   // M x D
    Mat varMat;                  // C, M x M
    double noiseVar = 0.0;
    Eigen::RowVectorXd offset;   // added to the mean (the data mean), 1 x D

    static GpPredictor make(const Kernel& kernel, double logBeta, const Mat& X, const Mat& Y, Approx approx,
                            const Mat& Xu, const Eigen::RowVectorXd& offset);
    int inputDim() const { return static_cast<int>(support.cols()); }
    int outputDim() const { return static_cast<int>(alpha.cols()); }
    int numSupport() const { return static_cast<int>(support.rows()); }

    void save(io::Container& c, const std::string& prefix) const;  // float32
    static GpPredictor load(const io::Container& c, const std::string& prefix);
};

// Scratch for one predictor; construct once, reuse for every frame.
struct PredictorWorkspace {
    PredictorWorkspace() = default;
    explicit PredictorWorkspace(const GpPredictor& p) { resize(p); }
    void resize(const GpPredictor& p);
    Eigen::RowVectorXd k, ck, dk, scratch, mean, resid;
};

// Mean into `mean` (1 x D); returns the variance (not computed, -1, if withVariance is false).
double gpPredict(const GpPredictor& p, const ConstRowRef& x,
                 RowRef mean, PredictorWorkspace& ws, bool withVariance = true);

// log N(y | mean(x), var(x) I); adds its gradient to dx (1 x q) and dy (1 x D) when non-null.
double gpPredictiveLogDensity(const GpPredictor& p, const ConstRowRef& x,
                              const ConstRowRef& y, RowRef* dx,
                              RowRef* dy, PredictorWorkspace& ws);

}  // namespace mp::gp

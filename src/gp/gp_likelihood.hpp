#pragma once
// Log marginal likelihood of a multi-output GP, Y (N x D) given inputs X (N x q),
// one kernel shared by all D outputs and Gaussian noise of precision beta:
//   exact: log N(Y | 0, K_ff + beta^-1 I), O(N^3);
//   DTC:   K_ff replaced by Q_ff = K_fu K_uu^-1 K_uf (M inducing points Xu);
//   FITC:  Q_ff + diag(K_ff - Q_ff)  (Quinonero-Candela & Rasmussen 2005;
//          Lawrence 2007), both O(N M^2) via the Woodbury identity, with only
//          M x M Cholesky factorisations.
// Analytic gradients wrt X, Xu, the kernel's log hyperparameters, log beta
// and (optionally) the outputs Y, which the GPDM dynamics needs because there
// the outputs are latent points too.
#include <string>

#include "gp/data_parallel.hpp"
#include "gp/kernel.hpp"

namespace mp::gp {

enum class Approx { Exact, Dtc, Fitc };
const char* approxName(Approx a);
Approx parseApprox(const std::string& name);  // "exact", "dtc", "fitc"; throws std::invalid_argument

struct GpGradient {
    Mat dX;          // N x q
    Mat dXu;         // M x q (sparse only, else empty)
    Vec dKernel;     // kernel.numParams()
    double dLogBeta = 0.0;
    Mat dY;          // N x D, filled only when requested
};

// Returns log p(Y | X); fills *grad (if not null) with its gradient.
// Xu is ignored (may be empty) for Approx::Exact. With `sum` (sparse only), X
// and Y are this rank's shard of the frames: the value and the gradients wrt
// Xu, the kernel and log beta are those of all ranks' frames, dX and dY this
// shard's rows.
double gpLogLikelihood(const Kernel& kernel, double logBeta, const Mat& X, const Mat& Y, Approx approx,
                       const Mat& Xu, GpGradient* grad, bool wantDY = false, const SumAcrossRanks* sum = nullptr);

// What prediction at new inputs needs: mean = k(x, S) alpha, variance
// = k(x, x) - k(x, S) C k(S, x) + 1/beta, with S the support points (X for the
// exact GP, Xu for the sparse ones).
struct PredictionVectors {
    Mat support;   // S, M x q
    Mat alpha;     // M x D
    Mat varMat;    // C, M x M
    double noiseVar = 0.0;
};
PredictionVectors predictionVectors(const Kernel& kernel, double logBeta, const Mat& X, const Mat& Y, Approx approx,
                                    const Mat& Xu);

}  // namespace mp::gp

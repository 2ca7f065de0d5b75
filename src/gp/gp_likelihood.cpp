#include "gp/gp_likelihood.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <utility>
#include <vector>
#include <stdexcept>

namespace mp::gp {

namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

// Absolute jitter added to K_uu: a fixed constant (not scaled by K) so the
// analytic gradient is exact for the jittered model.
constexpr double kInducingJitter = 1e-6;

// Cholesky of K + jitter I. If K is numerically indefinite the jitter grows
// tenfold per attempt, up to a tenth of the mean diagonal.
Eigen::LLT<Mat> choleskyWithJitter(const Mat& K, double jitter, const char* what) {
    const double limit = 0.1 * std::max(K.diagonal().mean(), 1e-12);
    for (double j = jitter;; j = std::max(10.0 * j, 1e-10)) {
        Mat Kj = K;
        Kj.diagonal().array() += j;
        Eigen::LLT<Mat> llt(Kj);
        if (llt.info() == Eigen::Success) return llt;
        if (j > limit) break;
    }
    throw std::runtime_error(std::string("GP: ") + what + " is not positive definite even with jitter");
}

void checkShapes(const Kernel& kernel, const Mat& X, const Mat& Y, Approx approx, const Mat& Xu) {
    if (X.rows() != Y.rows())
        throw std::invalid_argument("GP: X has " + std::to_string(X.rows()) + " rows but Y has " +
                                    std::to_string(Y.rows()));
    if (X.rows() == 0) throw std::invalid_argument("GP: no data points");
    if (kernel.inputDim() != 0 && X.cols() != kernel.inputDim())
        throw std::invalid_argument("GP: X columns do not match the kernel input dimension");
    if (approx != Approx::Exact && (Xu.rows() == 0 || Xu.cols() != X.cols()))
        throw std::invalid_argument("GP: sparse approximation needs inducing points with as many columns as X");
    if (!X.allFinite() || !Y.allFinite()) throw std::invalid_argument("GP: X or Y contains NaN/Inf");
}

// Shared factorisation of the sparse (DTC/FITC) covariance
// Sigma = Q_ff + Lambda, Q_ff = K_fu K_uu^-1 K_uf = V^T V with V = Lu^-1 K_uf,
// through A = K_uu + K_uf Lambda^-1 K_fu = Lu B Lu^T (Woodbury), B = I + V Lambda^-1 V^T
// (well conditioned). Every O(N) step is a plain matrix product (GEMM/SYRK,
// much faster than triangular solves with N right-hand sides), using the
// explicit inverse of the M x M triangular factor. The frames enter B and C
// only through the sums V Lambda^-1 V^T and V Lambda^-1 Y, reduced across
// ranks when the frames are sharded.
struct SparseFactors {
    Mat Kuf;      // M x N
    Mat Linv;     // Lu^-1, Lu = chol(K_uu + jitter)
    Mat V;        // Lu^-1 K_uf
    Mat Binv;     // B^-1
    Vec lambda;   // diagonal part of Sigma
    double logDetB = 0.0;  // log|A| - log|K_uu|
    Mat C;        // A^-1 K_uf Lambda^-1 Y, M x D
};

// Sums the blocks in place across ranks (one call, the blocks packed in order).
void sumBlocks(const SumAcrossRanks* sum, std::initializer_list<std::pair<double*, Eigen::Index>> blocks) {
    if (!sum) return;
    std::vector<double> buf;
    for (const auto& [p, n] : blocks) buf.insert(buf.end(), p, p + n);
    (*sum)(buf.data(), buf.size());
    size_t o = 0;
    for (const auto& [p, n] : blocks) {
        std::copy(buf.begin() + long(o), buf.begin() + long(o) + n, p);
        o += size_t(n);
    }
}

SparseFactors sparseFactors(const Kernel& kernel, double noiseVar, const Mat& X, const Mat& Y, Approx approx,
                            const Mat& Xu, const SumAcrossRanks* sum) {
    const Eigen::Index M = Xu.rows();
    const Mat I = Mat::Identity(M, M);
    SparseFactors f;
    const Eigen::LLT<Mat> Lu = choleskyWithJitter(kernel.sym(Xu), kInducingJitter, "K_uu");
    f.Linv = Lu.matrixL().solve(I);
    f.Kuf = kernel.cross(Xu, X);
    f.V.noalias() = f.Linv.triangularView<Eigen::Lower>() * f.Kuf;
    if (approx == Approx::Fitc)
        // K_ii - Q_ii >= 0 in exact arithmetic; clamp rounding noise.
        f.lambda = (kernel.diag(X) - f.V.colwise().squaredNorm().transpose()).cwiseMax(0.0).array() + noiseVar;
    else
        f.lambda = Vec::Constant(X.rows(), noiseVar);
    Mat VLV = Mat::Zero(M, M);  // V Lambda^-1 V^T by a symmetric rank update
    VLV.selfadjointView<Eigen::Lower>().rankUpdate(f.V * f.lambda.cwiseSqrt().cwiseInverse().asDiagonal());
    VLV = VLV.selfadjointView<Eigen::Lower>();
    Mat VLY = f.V * (f.lambda.cwiseInverse().asDiagonal() * Y);
    sumBlocks(sum, {{VLV.data(), VLV.size()}, {VLY.data(), VLY.size()}});
    const Eigen::LLT<Mat> LB = choleskyWithJitter(I + VLV, 0.0, "I + V Lambda^-1 V^T");
    f.logDetB = 2.0 * LB.matrixLLT().diagonal().array().log().sum();
    f.Binv = LB.solve(I);
    // C = Lu^-T B^-1 V Lambda^-1 Y.
    f.C.noalias() = f.Linv.transpose() * (f.Binv * VLY);
    return f;
}

double sparseLogLikelihood(const Kernel& kernel, double logBeta, const Mat& X, const Mat& Y, Approx approx,
                           const Mat& Xu, GpGradient* grad, bool wantDY, const SumAcrossRanks* sum) {
    const double noiseVar = std::exp(-logBeta);
    const double D = static_cast<double>(Y.cols());
    const SparseFactors f = sparseFactors(kernel, noiseVar, X, Y, approx, Xu, sum);
    const Vec lambdaInv = f.lambda.cwiseInverse();
    // alpha = Sigma^-1 Y = Lambda^-1 (Y - K_fu A^-1 K_uf Lambda^-1 Y), row by row.
    Mat alpha = Y;
    alpha.noalias() -= f.Kuf.transpose() * f.C;
    alpha = lambdaInv.asDiagonal() * alpha;
    // Sums over frames: [N, log|Lambda|, Y . alpha], then for the gradient
    // V alpha and (FITC) V diag(gLambda) V^T.
    double totals[3] = {static_cast<double>(X.rows()), f.lambda.array().log().sum(), Y.cwiseProduct(alpha).sum()};
    if (!grad) {
        sumBlocks(sum, {{totals, 3}});
        return -0.5 * D * (totals[1] + f.logDetB) - 0.5 * totals[2] - 0.5 * totals[0] * D * kLog2Pi;
    }

    // dL/dSigma = (alpha alpha^T - D Sigma^-1) / 2, never formed (N x N). Its
    // diagonal gives dL/dLambda; [Sigma^-1]_ii = 1/lambda_i - v_i^T B^-1 v_i / lambda_i^2.
    const Mat W = f.Binv * f.V;
    const Vec sigmaInvDiag =
        lambdaInv - lambdaInv.cwiseAbs2().cwiseProduct(f.V.cwiseProduct(W).colwise().sum().transpose());
    const Vec gLambda = 0.5 * (alpha.rowwise().squaredNorm() - D * sigmaInvDiag);
    // Sigma depends on K_uf and K_uu only through V = Lu^-1 K_uf: Q_ff = V^T V
    // and, for FITC, Lambda = diag(K_ff - Q_ff) + noise. With H = dL/dQ_ff,
    // dL/dV = 2 V H = (V alpha) alpha^T - D B^-1 V Lambda^-1 [- 2 V diag(gLambda)],
    // using V Sigma^-1 = B^-1 V Lambda^-1; then dK_uf = Lu^-T dL/dV and
    // dK_uu = -Lu^-T (V H V^T) Lu^-1 with V Sigma^-1 V^T = I - B^-1.
    Mat Va = f.V * alpha;
    Mat VGVt = Mat::Zero(Xu.rows(), Xu.rows());
    if (approx == Approx::Fitc) VGVt.noalias() = (f.V * gLambda.asDiagonal()) * f.V.transpose();
    sumBlocks(sum, {{totals, 3}, {Va.data(), Va.size()}, {VGVt.data(), VGVt.size()}});
    const double L = -0.5 * D * (totals[1] + f.logDetB) - 0.5 * totals[2] - 0.5 * totals[0] * D * kLog2Pi;
    Mat gV = Va * alpha.transpose();
    gV.noalias() -= D * (W * lambdaInv.asDiagonal());
    Mat VHVt = 0.5 * (Va * Va.transpose() - D * (Mat::Identity(Xu.rows(), Xu.rows()) - f.Binv));
    if (approx == Approx::Fitc) {
        gV -= 2.0 * (f.V * gLambda.asDiagonal());
        VHVt -= VGVt;
    }
    const auto LinvT = f.Linv.triangularView<Eigen::Lower>().transpose();
    const Mat gKuf = LinvT * gV;
    Mat gKuu = -(LinvT * VHVt) * f.Linv.triangularView<Eigen::Lower>();
    gKuu = 0.5 * (gKuu + gKuu.transpose()).eval();

    // This shard's frames' share (K_uf and the FITC diagonal), summed; then K_uu's, the same on every rank.
    grad->dX = Mat::Zero(X.rows(), X.cols());
    grad->dXu = Mat::Zero(Xu.rows(), Xu.cols());
    grad->dKernel = Vec::Zero(kernel.numParams());
    kernel.crossGrad(Xu, X, gKuf, &grad->dKernel, &grad->dXu, &grad->dX);
    if (approx == Approx::Fitc) kernel.diagGrad(X, gLambda, &grad->dKernel, &grad->dX);
    grad->dLogBeta = -noiseVar * gLambda.sum();
    sumBlocks(sum, {{grad->dKernel.data(), grad->dKernel.size()},
                    {grad->dXu.data(), grad->dXu.size()},
                    {&grad->dLogBeta, 1}});
    kernel.symGrad(Xu, gKuu, &grad->dKernel, &grad->dXu);
    if (wantDY) grad->dY = -alpha;
    return L;
}

double exactLogLikelihood(const Kernel& kernel, double logBeta, const Mat& X, const Mat& Y, GpGradient* grad,
                          bool wantDY) {
    const double noiseVar = std::exp(-logBeta);
    const double N = static_cast<double>(X.rows()), D = static_cast<double>(Y.cols());
    Mat K = kernel.sym(X);
    K.diagonal().array() += noiseVar;
    const Eigen::LLT<Mat> llt = choleskyWithJitter(K, 0.0, "K_ff + noise");
    const Mat alpha = llt.solve(Y);
    const double logDet = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
    const double L = -0.5 * D * logDet - 0.5 * Y.cwiseProduct(alpha).sum() - 0.5 * N * D * kLog2Pi;
    if (!grad) return L;
    Mat gK = alpha * alpha.transpose();
    gK.noalias() -= D * llt.solve(Mat::Identity(X.rows(), X.rows()));
    gK *= 0.5;
    grad->dX = Mat::Zero(X.rows(), X.cols());
    grad->dXu.resize(0, 0);
    grad->dKernel = Vec::Zero(kernel.numParams());
    kernel.symGrad(X, gK, &grad->dKernel, &grad->dX);
    grad->dLogBeta = -noiseVar * gK.trace();
    if (wantDY) grad->dY = -alpha;
    return L;
}

}  // namespace

const char* approxName(Approx a) {
    switch (a) {
        case Approx::Exact: return "exact";
        case Approx::Dtc: return "dtc";
        case Approx::Fitc: return "fitc";
    }
    return "?";
}

Approx parseApprox(const std::string& name) {
    if (name == "exact") return Approx::Exact;
    if (name == "dtc") return Approx::Dtc;
    if (name == "fitc") return Approx::Fitc;
    throw std::invalid_argument("unknown GP approximation '" + name + "' (expected exact, dtc or fitc)");
}

double gpLogLikelihood(const Kernel& kernel, double logBeta, const Mat& X, const Mat& Y, Approx approx,
                       const Mat& Xu, GpGradient* grad, bool wantDY, const SumAcrossRanks* sum) {
    checkShapes(kernel, X, Y, approx, Xu);
    if (approx == Approx::Exact) {
        if (sum) throw std::invalid_argument("GP: the exact GP cannot be evaluated on shards of the frames");
        return exactLogLikelihood(kernel, logBeta, X, Y, grad, wantDY);
    }
    return sparseLogLikelihood(kernel, logBeta, X, Y, approx, Xu, grad, wantDY, sum);
}

PredictionVectors predictionVectors(const Kernel& kernel, double logBeta, const Mat& X, const Mat& Y, Approx approx,
                                    const Mat& Xu) {
    checkShapes(kernel, X, Y, approx, Xu);
    PredictionVectors p;
    p.noiseVar = std::exp(-logBeta);
    if (approx == Approx::Exact) {
        Mat K = kernel.sym(X);
        K.diagonal().array() += p.noiseVar;
        const Eigen::LLT<Mat> llt = choleskyWithJitter(K, 0.0, "K_ff + noise");
        p.support = X;
        p.alpha = llt.solve(Y);
        p.varMat = llt.solve(Mat::Identity(X.rows(), X.rows()));
        return p;
    }
    // Mean weights A^-1 K_uf Lambda^-1 Y, variance matrix K_uu^-1 - A^-1.
    const SparseFactors f = sparseFactors(kernel, p.noiseVar, X, Y, approx, Xu, nullptr);
    p.support = Xu;
    p.alpha = f.C;
    p.varMat = f.Linv.transpose() * (Mat::Identity(Xu.rows(), Xu.rows()) - f.Binv) * f.Linv;
    p.varMat = 0.5 * (p.varMat + p.varMat.transpose()).eval();
    return p;
}

}  // namespace mp::gp

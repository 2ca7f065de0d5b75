#include "gp/gp_likelihood.hpp"

#include <Eigen/Cholesky>
#include <cmath>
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

// Shared factorisation of the sparse (DTC/FITC) covariance Q_ff + Lambda.
struct SparseFactors {
    Eigen::LLT<Mat> Lu;  // chol(K_uu + jitter)
    Mat V;               // Lu^-1 K_uf, so Q_ff = V^T V
    Vec lambda;          // diagonal part of the covariance
    Mat VL;              // V Lambda^-1
    Eigen::LLT<Mat> LB;  // chol(B), B = I + V Lambda^-1 V^T
    Mat C;               // B^-1 V Lambda^-1 Y
};

SparseFactors sparseFactors(const Kernel& kernel, double noiseVar, const Mat& X, const Mat& Y, Approx approx,
                            const Mat& Xu) {
    SparseFactors f;
    f.Lu = choleskyWithJitter(kernel.sym(Xu), kInducingJitter, "K_uu");
    f.V = f.Lu.matrixL().solve(kernel.cross(Xu, X));
    if (approx == Approx::Fitc)
        // K_ii - Q_ii >= 0 in exact arithmetic; clamp rounding noise.
        f.lambda = (kernel.diag(X) - f.V.colwise().squaredNorm().transpose()).cwiseMax(0.0).array() + noiseVar;
    else
        f.lambda = Vec::Constant(X.rows(), noiseVar);
    f.VL = f.V * f.lambda.cwiseInverse().asDiagonal();
    Mat B = Mat::Identity(Xu.rows(), Xu.rows());
    B.noalias() += f.VL * f.V.transpose();
    f.LB = choleskyWithJitter(B, 0.0, "I + V Lambda^-1 V^T");
    f.C = f.LB.solve(f.VL * Y);
    return f;
}

double sparseLogLikelihood(const Kernel& kernel, double logBeta, const Mat& X, const Mat& Y, Approx approx,
                           const Mat& Xu, GpGradient* grad, bool wantDY) {
    const double noiseVar = std::exp(-logBeta);
    const double N = static_cast<double>(X.rows()), D = static_cast<double>(Y.cols());
    const SparseFactors f = sparseFactors(kernel, noiseVar, X, Y, approx, Xu);
    // alpha = (Q_ff + Lambda)^-1 Y by Woodbury.
    const Mat alpha = f.lambda.cwiseInverse().asDiagonal() * (Y - f.V.transpose() * f.C);
    const Mat& LBm = f.LB.matrixLLT();
    const double logDet = f.lambda.array().log().sum() + 2.0 * LBm.diagonal().array().log().sum();
    const double L = -0.5 * D * logDet - 0.5 * Y.cwiseProduct(alpha).sum() - 0.5 * N * D * kLog2Pi;
    if (!grad) return L;

    // dL/dLambda_ii = (|alpha_i|^2 - D [Sigma^-1]_ii) / 2, [Sigma^-1]_ii = 1/lambda_i - |W_i|^2.
    const Mat W = f.LB.matrixL().solve(f.VL);  // LB^-1 V Lambda^-1
    const Vec sigmaInvDiag = f.lambda.cwiseInverse() - W.colwise().squaredNorm().transpose();
    const Vec gLambda = 0.5 * (alpha.rowwise().squaredNorm() - D * sigmaInvDiag);
    // dL/dV = V (alpha alpha^T - D Sigma^-1), and V Sigma^-1 = B^-1 V Lambda^-1.
    Mat gV = (f.V * alpha) * alpha.transpose();
    gV.noalias() -= D * f.LB.matrixU().solve(W);
    if (approx == Approx::Fitc) gV -= 2.0 * f.V * gLambda.asDiagonal();  // lambda_i depends on |v_i|^2

    // Back through V = Lu^-1 K_uf: dK_uf = Lu^-T gV, dK_uu = -Lu^-T (gV V^T) Lu^-1 / 2.
    const Mat gKuf = f.Lu.matrixU().solve(gV);
    Mat T = gV * f.V.transpose();
    T = 0.5 * (T + T.transpose()).eval();
    const Mat gKuu = -0.5 * f.Lu.matrixU().solve(f.Lu.matrixU().solve(T).transpose().eval()).transpose();

    grad->dX = Mat::Zero(X.rows(), X.cols());
    grad->dXu = Mat::Zero(Xu.rows(), Xu.cols());
    grad->dKernel = Vec::Zero(kernel.numParams());
    kernel.crossGrad(Xu, X, gKuf, &grad->dKernel, &grad->dXu, &grad->dX);
    kernel.symGrad(Xu, gKuu, &grad->dKernel, &grad->dXu);
    if (approx == Approx::Fitc) kernel.diagGrad(X, gLambda, &grad->dKernel, &grad->dX);
    grad->dLogBeta = -noiseVar * gLambda.sum();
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
                       const Mat& Xu, GpGradient* grad, bool wantDY) {
    checkShapes(kernel, X, Y, approx, Xu);
    if (approx == Approx::Exact) return exactLogLikelihood(kernel, logBeta, X, Y, grad, wantDY);
    return sparseLogLikelihood(kernel, logBeta, X, Y, approx, Xu, grad, wantDY);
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
    // A = K_uu + K_uf Lambda^-1 K_fu = Lu B Lu^T: mean weights A^-1 K_uf Lambda^-1 Y = Lu^-T C,
    // variance matrix K_uu^-1 - A^-1 = Lu^-T (I - B^-1) Lu^-1.
    const SparseFactors f = sparseFactors(kernel, p.noiseVar, X, Y, approx, Xu);
    const int M = static_cast<int>(Xu.rows());
    p.support = Xu;
    p.alpha = f.Lu.matrixU().solve(f.C);
    const Mat inner = Mat::Identity(M, M) - f.LB.solve(Mat::Identity(M, M));
    p.varMat = f.Lu.matrixU().solve(f.Lu.matrixU().solve(inner).transpose().eval()).transpose();
    p.varMat = 0.5 * (p.varMat + p.varMat.transpose()).eval();
    return p;
}

}  // namespace mp::gp

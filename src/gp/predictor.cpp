#include "gp/predictor.hpp"

#include <cmath>

#include "io/checked.hpp"

namespace mp::gp {

namespace {
constexpr double kLog2Pi = 1.8378770664093454836;
}

GpPredictor GpPredictor::make(const Kernel& kernel, double logBeta, const Mat& X, const Mat& Y, Approx approx,
                              const Mat& Xu, const Eigen::RowVectorXd& offset) {
    if (offset.size() != Y.cols()) throw std::invalid_argument("GpPredictor: offset has the wrong length");
    PredictionVectors v = predictionVectors(kernel, logBeta, X, Y, approx, Xu);
    GpPredictor p;
    p.kernel = kernel;
    p.support = std::move(v.support);
    p.alpha = std::move(v.alpha);
    p.varMat = std::move(v.varMat);
    p.noiseVar = v.noiseVar;
    p.offset = offset;
    return p;
}

void GpPredictor::save(io::Container& c, const std::string& prefix) const {
    kernel.save(c, prefix + "kernel/");
    c.putMatrix(prefix + "support", support.cast<float>());
    c.putMatrix(prefix + "alpha", alpha.cast<float>());
    c.putMatrix(prefix + "var_mat", varMat.cast<float>());
    c.putVector(prefix + "noise_var", Eigen::VectorXf::Constant(1, static_cast<float>(noiseVar)));
    c.putVector(prefix + "offset", offset.transpose().cast<float>());
}

GpPredictor GpPredictor::load(const io::Container& c, const std::string& prefix) {
    const io::Fields f(c, prefix);
    GpPredictor p;
    p.kernel = Kernel::load(c, prefix + "kernel/");
    const int q = p.kernel.inputDim();
    const Eigen::MatrixXf support = f.matrix("support", io::Extent::between(1, kMaxSupport),
                                             io::Extent::exactly(q, "the kernel's input_dim"));
    const int64_t M = support.rows();
    const Eigen::MatrixXf alpha = f.matrix("alpha", io::Extent::exactly(M, "one row per support point"),
                                           io::Extent::between(1, kMaxOutputDim));
    const Eigen::MatrixXf varMat = f.matrix("var_mat", io::Extent::exactly(M, "support points"),
                                            io::Extent::exactly(M, "support points"));
    const Eigen::VectorXf noise = f.vector("noise_var", io::Extent::exactly(1));
    if (!(noise[0] >= 1e-30f)) f.fail("noise_var", "is " + std::to_string(noise[0]) + ": it must be positive");
    const Eigen::VectorXf offset = f.vector("offset", io::Extent::exactly(alpha.cols(), "the columns of 'alpha'"));
    p.support = support.cast<double>();
    p.alpha = alpha.cast<double>();
    p.varMat = varMat.cast<double>();
    p.noiseVar = noise[0];
    p.offset = offset.cast<double>().transpose();
    return p;
}

void PredictorWorkspace::resize(const GpPredictor& p) {
    for (Eigen::RowVectorXd* v : {&k, &ck, &dk, &scratch}) v->resize(p.numSupport());
    mean.resize(p.outputDim());
    resid.resize(p.outputDim());
}

double gpPredict(const GpPredictor& p, const ConstRowRef& x,
                 RowRef mean, PredictorWorkspace& ws, bool withVariance) {
    p.kernel.crossRow(x, p.support, ws.k);
    mean.noalias() = ws.k * p.alpha;
    mean += p.offset;
    if (!withVariance) return -1.0;
    ws.ck.noalias() = ws.k * p.varMat;
    // Clamp at the noise: k(x,x) - k C k >= 0 in exact arithmetic.
    return std::max(p.kernel.diagAt(x) - ws.ck.dot(ws.k), 0.0) + p.noiseVar;
}

double gpPredictiveLogDensity(const GpPredictor& p, const ConstRowRef& x,
                              const ConstRowRef& y, RowRef* dx,
                              RowRef* dy, PredictorWorkspace& ws) {
    const double var = gpPredict(p, x, ws.mean, ws);
    const double D = static_cast<double>(p.outputDim());
    ws.resid = y - ws.mean;
    const double r2 = ws.resid.squaredNorm();
    const double L = -0.5 * D * (kLog2Pi + std::log(var)) - 0.5 * r2 / var;
    if (dy) *dy -= ws.resid / var;
    if (dx) {
        // dL/dmean = resid / var; dL/dvar = (r2 / var - D) / (2 var), zero where the clamp is active.
        const bool clamped = var <= p.noiseVar;
        const double gVar = clamped ? 0.0 : 0.5 * (r2 / var - D) / var;
        ws.dk.noalias() = ws.resid * p.alpha.transpose();  // plain operands: no temporary
        ws.dk = ws.dk / var - (2.0 * gVar) * ws.ck;
        p.kernel.crossRowGrad(x, p.support, ws.dk, gVar, *dx, ws.scratch);
    }
    return L;
}

}  // namespace mp::gp

#include "gp/predictor.hpp"

#include <cmath>

#include "io/container.hpp"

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
    GpPredictor p;
    p.kernel = Kernel::load(c, prefix + "kernel/");
    p.support = c.matrix(prefix + "support").cast<double>();
    p.alpha = c.matrix(prefix + "alpha").cast<double>();
    p.varMat = c.matrix(prefix + "var_mat").cast<double>();
    const Eigen::VectorXf noise = c.vector(prefix + "noise_var");
    p.offset = c.vector(prefix + "offset").cast<double>().transpose();
    const Eigen::Index M = p.support.rows();
    if (noise.size() != 1 || !(noise[0] > 0.0f) || p.alpha.rows() != M || p.varMat.rows() != M ||
        p.varMat.cols() != M || p.offset.size() != p.alpha.cols() || p.support.cols() != p.kernel.inputDim())
        throw io::FormatError("GP predictor '" + prefix + "': inconsistent arrays");
    p.noiseVar = noise[0];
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

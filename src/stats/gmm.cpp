#include "stats/gmm.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/random.hpp"
#include "io/checked.hpp"
#include "io/container.hpp"
#include "stats/kmeans.hpp"

namespace mp::stats {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;
constexpr int64_t kMaxComponents = 4096, kMaxDim = 4096;

std::string at(Eigen::Index i, Eigen::Index j) { return "(" + std::to_string(i) + ", " + std::to_string(j) + ")"; }

// "" if the parameters make a mixture, else "<field>: <problem>".
std::string problem(const Eigen::VectorXf& w, const Eigen::MatrixXf& mu, const Eigen::MatrixXf& var) {
    if (w.size() == 0) return "weights: no components";
    if (mu.rows() != w.size() || mu.cols() == 0)
        return "means: " + std::to_string(mu.rows()) + " x " + std::to_string(mu.cols()) + ", expected " +
               std::to_string(w.size()) + " rows (one per weight) of at least one column";
    if (var.rows() != mu.rows() || var.cols() != mu.cols())
        return "variances: " + std::to_string(var.rows()) + " x " + std::to_string(var.cols()) +
               ", expected the means' " + std::to_string(mu.rows()) + " x " + std::to_string(mu.cols());
    for (Eigen::Index m = 0; m < w.size(); ++m)
        if (!(std::isfinite(w[m]) && w[m] > 0.0f)) return "weights: entry " + std::to_string(m) + " is not positive and finite";
    if (std::abs(w.cast<double>().sum() - 1.0) > 1e-3) return "weights: they sum to " + std::to_string(w.sum()) + ", not 1";
    for (Eigen::Index m = 0; m < mu.rows(); ++m)
        for (Eigen::Index d = 0; d < mu.cols(); ++d) {
            if (!std::isfinite(mu(m, d))) return "means: entry " + at(m, d) + " is not finite";
            if (!(std::isfinite(var(m, d)) && var(m, d) > 0.0f))
                return "variances: entry " + at(m, d) + " is not positive and finite";
        }
    return "";
}

// Log-sum-exp of logs[0..n), one pass (the running maximum rescales the sum).
template <typename F>
double logSumExp(Eigen::Index n, F&& logAt) {
    double max = -std::numeric_limits<double>::infinity(), sum = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
        const double l = logAt(i);
        if (l > max) {
            sum = sum * std::exp(max - l) + 1.0;
            max = l;
        } else {
            sum += std::exp(l - max);
        }
    }
    return max + std::log(sum);
}

// k-means++ can put two seeds in one cluster and Lloyd never separates them
// (on the test's three clusters 2 seeds in 40 do): of `restarts` runs, the
// one with the least squared error.
KMeansResult bestKMeans(const Eigen::MatrixXd& x, int k, const GmmOptions& o) {
    Rng seeds(o.seed);
    KMeansResult best;
    double bestError = std::numeric_limits<double>::infinity();
    for (int r = 0; r < o.restarts; ++r) {
        KMeansResult km = kmeans(x, k, seeds.next());
        double error = 0.0;
        for (Eigen::Index i = 0; i < x.rows(); ++i) error += (x.row(i) - km.centres.row(km.labels[size_t(i)])).squaredNorm();
        if (error < bestError) {
            bestError = error;
            best = std::move(km);
        }
    }
    return best;
}

}  // namespace

DiagonalGmm::DiagonalGmm(Eigen::VectorXf weights, Eigen::MatrixXf means, Eigen::MatrixXf variances)
    : weights_(std::move(weights)), means_(std::move(means)), variances_(std::move(variances)) {
    const std::string p = problem(weights_, means_, variances_);
    if (!p.empty()) throw std::invalid_argument("DiagonalGmm " + p);
    mean_ = means_.cast<double>();
    invVar_ = variances_.cast<double>().cwiseInverse();
    logConst_.resize(components());
    for (int m = 0; m < components(); ++m)
        logConst_[m] = std::log(double(weights_[m])) -
                       0.5 * (dim() * kLog2Pi + variances_.row(m).cast<double>().array().log().sum());
}

double DiagonalGmm::logLikelihood(const float* x) const {
    const int d = dim();
    return logSumExp(components(), [&](Eigen::Index m) {
        const double* mu = mean_.row(m).data();
        const double* iv = invVar_.row(m).data();
        double q = 0.0;
        for (int k = 0; k < d; ++k) {
            const double e = x[k] - mu[k];
            q += e * e * iv[k];
        }
        return logConst_[m] - 0.5 * q;
    });
}

Eigen::VectorXd DiagonalGmm::logLikelihoods(const Eigen::MatrixXf& x) const {
    if (x.cols() != dim()) throw std::invalid_argument("DiagonalGmm::logLikelihoods: vectors of the wrong size");
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = x;
    Eigen::VectorXd ll(x.rows());
    for (Eigen::Index t = 0; t < x.rows(); ++t) ll[t] = logLikelihood(rows.row(t).data());
    return ll;
}

DiagonalGmm DiagonalGmm::fit(const Eigen::MatrixXf& data, const GmmOptions& o) {
    const Eigen::Index n = data.rows(), dims = data.cols(), k = o.components;
    if (k < 1 || n < k || dims < 1)
        throw std::invalid_argument("DiagonalGmm::fit: " + std::to_string(n) + " frames of dimension " +
                                    std::to_string(dims) + " for " + std::to_string(k) + " components");
    if (!data.allFinite()) throw std::invalid_argument("DiagonalGmm::fit: data not finite");
    if (!(o.varianceFloor > 0.0) || !(o.tolerance >= 0.0) || o.maxIterations < 0 || o.restarts < 1)
        throw std::invalid_argument(
            "DiagonalGmm::fit: varianceFloor must be > 0, tolerance >= 0, maxIterations >= 0, restarts >= 1");
    const Eigen::MatrixXd x = data.cast<double>();
    const Eigen::MatrixXd x2 = x.array().square();
    const Eigen::RowVectorXd globalMean = x.colwise().mean();
    // A constant dimension still gets a positive floor.
    const Eigen::RowVectorXd globalVar = (x2.colwise().mean() - globalMean.cwiseAbs2()).cwiseMax(1e-6);
    const Eigen::RowVectorXd floor = o.varianceFloor * globalVar;

    // Sufficient statistics -> parameters, floored: occupancy [k], sums of x and x^2 [k, D].
    // A component that never gets frames keeps the data's mean and variance.
    Eigen::VectorXd w(k);
    Eigen::MatrixXd mu = globalMean.replicate(k, 1), var = globalVar.replicate(k, 1);
    const auto update = [&](const Eigen::VectorXd& occ, const Eigen::MatrixXd& sx, const Eigen::MatrixXd& sx2) {
        for (Eigen::Index m = 0; m < k; ++m) {
            if (occ[m] < 1e-3) continue;  // (almost) no frames: keep the component as it was
            mu.row(m) = sx.row(m) / occ[m];
            var.row(m) = (sx2.row(m) / occ[m] - mu.row(m).cwiseAbs2()).cwiseMax(floor);
        }
        w = occ.cwiseMax(1e-3) / occ.cwiseMax(1e-3).sum();
    };

    const KMeansResult km = bestKMeans(x, int(k), o);
    Eigen::MatrixXd hard = Eigen::MatrixXd::Zero(n, k);
    for (Eigen::Index i = 0; i < n; ++i) hard(i, km.labels[size_t(i)]) = 1.0;
    update(hard.colwise().sum().transpose(), hard.transpose() * x, hard.transpose() * x2);

    double previous = -std::numeric_limits<double>::infinity();
    for (int it = 0; it < o.maxIterations; ++it) {
        // log w_m N(x_i; mu_m, var_m) for all i, m through three products.
        const Eigen::MatrixXd iv = var.cwiseInverse();
        const Eigen::VectorXd c =
            w.array().log() - 0.5 * (dims * kLog2Pi + var.array().log().rowwise().sum());
        Eigen::MatrixXd logp = x * (mu.cwiseProduct(iv)).transpose() - 0.5 * x2 * iv.transpose();
        logp.rowwise() += (c - 0.5 * mu.cwiseAbs2().cwiseProduct(iv).rowwise().sum()).transpose();
        // Responsibilities, normalised row by row in log space.
        double total = 0.0;
        for (Eigen::Index i = 0; i < n; ++i) {
            const double lse = logSumExp(k, [&](Eigen::Index m) { return logp(i, m); });
            total += lse;
            logp.row(i) = (logp.row(i).array() - lse).exp();
        }
        const double mean = total / double(n);
        if (mean - previous < o.tolerance) break;
        previous = mean;
        update(logp.colwise().sum().transpose(), logp.transpose() * x, logp.transpose() * x2);
    }
    return DiagonalGmm(w.cast<float>(), mu.cast<float>(), var.cast<float>());
}

void DiagonalGmm::save(io::Container& c, const std::string& prefix) const {
    c.putVector(prefix + "/weights", weights_);
    c.putMatrix(prefix + "/means", means_);
    c.putMatrix(prefix + "/variances", variances_);
}

DiagonalGmm DiagonalGmm::load(const io::Container& c, const std::string& prefix) {
    // Shapes and finiteness checked before anything is read (io/checked), then the mixture's own rules.
    const io::Fields f(c, prefix + "/");
    const Eigen::VectorXf w = f.vector("weights", io::Extent::between(1, kMaxComponents));
    const Eigen::MatrixXf mu =
        f.matrix("means", io::Extent::exactly(w.size(), "one row per weight"), io::Extent::between(1, kMaxDim));
    const Eigen::MatrixXf var = f.matrix("variances", io::Extent::exactly(mu.rows(), "the rows of 'means'"),
                                         io::Extent::exactly(mu.cols(), "the columns of 'means'"));
    const std::string p = problem(w, mu, var);
    if (!p.empty()) throw io::FormatError(prefix + "/" + p);
    return DiagonalGmm(w, mu, var);
}

}  // namespace mp::stats

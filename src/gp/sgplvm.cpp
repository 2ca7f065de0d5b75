#include "gp/sgplvm.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "common/random.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace mp::gp {

namespace {

void require(bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("SgplvmConfig: " + what);
}

Approx dynamicsApprox(const SgplvmConfig& cfg) { return cfg.approx; }
bool sparse(Approx a) { return a != Approx::Exact; }

Mat concatRows(const std::vector<Eigen::MatrixXf>& seqs) {
    Eigen::Index rows = 0;
    for (const auto& s : seqs) rows += s.rows();
    Mat out(rows, seqs.front().cols());
    Eigen::Index r = 0;
    for (const auto& s : seqs) {
        out.middleRows(r, s.rows()) = s.cast<double>();
        r += s.rows();
    }
    return out;
}

double meanVariance(const Mat& centred) { return centred.squaredNorm() / static_cast<double>(centred.size()); }

GpComponent observationGp(const Mat& centred, int q) {
    const double v = std::max(meanVariance(centred), 1e-12);
    GpComponent c;
    c.kernel.addRbf(q, true, v, 1.0).addBias(0.1 * v);
    c.logBeta = -std::log(0.1 * v);  // start with noise at 10% of the variance
    return c;
}

// Each evaluation allocates and frees several M x N temporaries (48 MB each at
// N = 30,000, M = 200). glibc hands blocks that large back to the OS on free,
// so every evaluation paid the page faults again: measured 1.74 s -> 0.66 s
// CPU per evaluation at N = 10,000 once the memory is kept for reuse.
void keepFreedMemoryForReuse() {
#if defined(__GLIBC__)
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

// Cholesky failures at trial points become +inf so the optimiser backs off.
Objective guarded(const SgplvmObjective& obj) {
    return [&obj](const Vec& theta, Vec& grad) {
        try {
            return obj(theta, grad);
        } catch (const std::runtime_error&) {
            grad.setZero();
            return std::numeric_limits<double>::infinity();
        }
    };
}

// Rank `rank`'s share of the sequences: a contiguous run, cut where the
// cumulative frame count crosses rank/ranks of the total; rows of the data
// already centred on the means of all frames, from row `firstRow`.
struct Shard {
    SgplvmData data;
    int firstRow = 0;
};

Shard shardOf(const SgplvmData& d, int rank, int ranks) {
    const int S = static_cast<int>(d.spans.size());
    if (ranks > S) throw std::invalid_argument("SGPLVM: " + std::to_string(ranks) + " ranks for " + std::to_string(S) +
                                               " sequences");
    // Boundaries b[r] (first sequence of rank r), every rank at least one sequence.
    const double N = static_cast<double>(d.Y.rows());
    std::vector<int> b(size_t(ranks) + 1, S);
    b[0] = 0;
    for (int r = 1; r < ranks; ++r) {
        int s = 0;
        while (s < S && d.spans[size_t(s)].start < N * r / ranks) ++s;
        b[size_t(r)] = std::clamp(s, b[size_t(r) - 1] + 1, S - (ranks - r));
    }
    const int from = b[size_t(rank)], to = b[size_t(rank) + 1];
    Shard shard;
    SgplvmData& out = shard.data;
    out.audioMean = d.audioMean;
    out.visualMean = d.visualMean;
    const int first = d.spans[size_t(from)].start, end = d.spans[size_t(to - 1)].start + d.spans[size_t(to - 1)].length;
    out.Y = d.Y.middleRows(first, end - first);
    out.Z = d.Z.middleRows(first, end - first);
    for (int s = from; s < to; ++s) out.spans.push_back({d.spans[size_t(s)].start - first, d.spans[size_t(s)].length});
    out.transitions = makeTransitions(out.spans, end - first);
    if (out.transitions.from.empty())
        throw std::invalid_argument("SGPLVM: rank " + std::to_string(rank) + "'s sequences have no transitions");
    shard.firstRow = first;
    return shard;
}

}  // namespace

void SgplvmConfig::validate() const {
    require(latentDim >= 1, "latentDim must be >= 1");
    require(approx == Approx::Exact || numInducing >= 1, "numInducing must be >= 1 for a sparse GP");
    require(maxIterations >= 0, "maxIterations must be >= 0");
    require(dynamicsNoiseVar > 0.0, "dynamicsNoiseVar must be > 0");
    require(dynamicsWeight >= 0.0, "dynamicsWeight must be >= 0");
    require(!dynamics || approx == Approx::Exact || dynamicsInducing >= 1, "dynamicsInducing must be >= 1");
}

SgplvmData makeSgplvmData(const std::vector<Eigen::MatrixXf>& audioSeqs, const std::vector<Eigen::MatrixXf>& visualSeqs) {
    if (audioSeqs.empty()) throw std::invalid_argument("SGPLVM: no training sequences");
    if (audioSeqs.size() != visualSeqs.size())
        throw std::invalid_argument("SGPLVM: " + std::to_string(audioSeqs.size()) + " audio but " +
                                    std::to_string(visualSeqs.size()) + " visual sequences");
    SgplvmData d;
    int start = 0;
    for (size_t i = 0; i < audioSeqs.size(); ++i) {
        const auto &a = audioSeqs[i], &v = visualSeqs[i];
        const std::string which = "SGPLVM: sequence " + std::to_string(i);
        if (a.rows() == 0) throw std::invalid_argument(which + " is empty");
        if (a.rows() != v.rows())
            throw std::invalid_argument(which + " has " + std::to_string(a.rows()) + " audio but " +
                                        std::to_string(v.rows()) + " visual frames");
        if (a.cols() != audioSeqs[0].cols() || v.cols() != visualSeqs[0].cols())
            throw std::invalid_argument(which + " has a different feature dimension");
        if (!a.allFinite() || !v.allFinite()) throw std::invalid_argument(which + " contains NaN/Inf");
        d.spans.push_back({start, static_cast<int>(a.rows())});
        start += static_cast<int>(a.rows());
    }
    const Mat Y = concatRows(audioSeqs), Z = concatRows(visualSeqs);
    d.audioMean = Y.colwise().mean();
    d.visualMean = Z.colwise().mean();
    d.Y = Y.rowwise() - d.audioMean;
    d.Z = Z.rowwise() - d.visualMean;
    d.transitions = makeTransitions(d.spans, start);
    return d;
}

Mat pcaLatentInit(const Mat& Y, const Mat& Z, int q) {
    if (q > Y.cols() + Z.cols())
        throw std::invalid_argument("SGPLVM: latent dimension exceeds the data dimension");
    // Scale each view to unit total variance so neither dominates the components.
    const double N = static_cast<double>(Y.rows());
    Mat C(Y.rows(), Y.cols() + Z.cols());
    C << Y / std::sqrt(std::max(Y.squaredNorm() / N, 1e-300)), Z / std::sqrt(std::max(Z.squaredNorm() / N, 1e-300));
    const Eigen::SelfAdjointEigenSolver<Mat> eig((C.transpose() * C) / N);
    Mat V = eig.eigenvectors().rightCols(q).rowwise().reverse();  // descending eigenvalues
    for (int k = 0; k < q; ++k) {  // canonical sign: largest entry positive
        Eigen::Index i;
        V.col(k).cwiseAbs().maxCoeff(&i);
        if (V(i, k) < 0) V.col(k) *= -1.0;
    }
    Mat X = C * V;
    const double s = std::sqrt(X.col(0).squaredNorm() / N);
    return X / std::max(s, 1e-300);
}

// ---- Objective ---------------------------------------------------------------

SgplvmObjective::SgplvmObjective(const SgplvmData& data, const SgplvmConfig& cfg, const SgplvmParams& shape,
                                 DataParallel parallel)
    : data_(data), cfg_(cfg), shape_(shape), parallel_(std::move(parallel)) {
    if (parallel_.sum && (cfg_.learnLatent || !sparse(cfg_.approx)))
        throw std::invalid_argument("SgplvmObjective: data-parallel evaluation needs the latent held fixed and a sparse GP");
    numParams_ = static_cast<int>(pack(shape).size());
}

Vec SgplvmObjective::pack(const SgplvmParams& p) const {
    std::vector<double> v;
    auto put = [&](const double* x, Eigen::Index n) { v.insert(v.end(), x, x + n); };
    auto putVec = [&](const Vec& x) { put(x.data(), x.size()); };
    if (cfg_.learnLatent) put(p.X.data(), p.X.size());
    if (sparse(cfg_.approx)) {
        put(p.audio.inducing.data(), p.audio.inducing.size());
        if (!cfg_.sharedInducing) put(p.visual.inducing.data(), p.visual.inducing.size());
    }
    if (cfg_.dynamics && sparse(dynamicsApprox(cfg_))) put(p.dyn.inducing.data(), p.dyn.inducing.size());
    putVec(p.audio.kernel.params());
    v.push_back(p.audio.logBeta);
    putVec(p.visual.kernel.params());
    v.push_back(p.visual.logBeta);
    if (cfg_.dynamics) {
        putVec(p.dyn.kernel.params());
        if (cfg_.learnDynamicsNoise) v.push_back(p.dyn.logBeta);
    }
    return Eigen::Map<const Vec>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void SgplvmObjective::unpack(const Vec& theta, SgplvmParams& p) const {
    if (theta.size() != numParams_)
        throw std::invalid_argument("SgplvmObjective: expected " + std::to_string(numParams_) + " parameters");
    Eigen::Index o = 0;
    auto take = [&](double* x, Eigen::Index n) {
        Eigen::Map<Vec>(x, n) = theta.segment(o, n);
        o += n;
    };
    auto takeVec = [&](Eigen::Index n) {
        o += n;
        return Vec(theta.segment(o - n, n));
    };
    if (cfg_.learnLatent) take(p.X.data(), p.X.size());
    if (sparse(cfg_.approx)) {
        take(p.audio.inducing.data(), p.audio.inducing.size());
        if (cfg_.sharedInducing)
            p.visual.inducing = p.audio.inducing;
        else
            take(p.visual.inducing.data(), p.visual.inducing.size());
    }
    if (cfg_.dynamics && sparse(dynamicsApprox(cfg_))) take(p.dyn.inducing.data(), p.dyn.inducing.size());
    p.audio.kernel.setParams(takeVec(p.audio.kernel.numParams()));
    p.audio.logBeta = theta[o++];
    p.visual.kernel.setParams(takeVec(p.visual.kernel.numParams()));
    p.visual.logBeta = theta[o++];
    if (cfg_.dynamics) {
        p.dyn.kernel.setParams(takeVec(p.dyn.kernel.numParams()));
        if (cfg_.learnDynamicsNoise) p.dyn.logBeta = theta[o++];
    }
}

double SgplvmObjective::evaluate(const Vec& theta, Vec* grad, Terms* terms) const {
    SgplvmParams p = shape_;
    unpack(theta, p);
    return evaluate(p, grad, terms);
}

// f = -(audio + visual + w dynamics) at p, its latent points included; with
// `grad`, the gradient wrt the packed parameters (X's part only when the
// latent is learnt).
double SgplvmObjective::evaluate(const SgplvmParams& p, Vec* grad, Terms* terms) const {
    const Mat& X = p.X;
    if (X.rows() != data_.Y.rows() || X.cols() != cfg_.latentDim)
        throw std::invalid_argument("SgplvmObjective: the latent points are " + std::to_string(X.rows()) + " x " +
                                    std::to_string(X.cols()) + ", expected " + std::to_string(data_.Y.rows()) +
                                    " x " + std::to_string(cfg_.latentDim));
    GpGradient gA, gZ, gD;
    const bool wantGrad = grad != nullptr;
    Terms t;
    t.audio = gpLogLikelihood(p.audio.kernel, p.audio.logBeta, X, data_.Y, cfg_.approx, p.audio.inducing,
                              wantGrad ? &gA : nullptr, false, sum());
    t.visual = gpLogLikelihood(p.visual.kernel, p.visual.logBeta, X, data_.Z, cfg_.approx, p.visual.inducing,
                               wantGrad ? &gZ : nullptr, false, sum());
    Mat dXdyn = Mat::Zero(X.rows(), X.cols());
    if (cfg_.dynamics)
        t.dynamics = dynamicsLogPrior(p.dyn.kernel, p.dyn.logBeta, X, data_.transitions, dynamicsApprox(cfg_),
                                      p.dyn.inducing, wantGrad ? &dXdyn : nullptr, wantGrad ? &gD : nullptr, sum());
    if (terms) *terms = t;
    const double w = cfg_.dynamicsWeight;
    const double f = -(t.audio + t.visual + w * t.dynamics);
    if (!wantGrad) return f;
    const Mat dLdX = gA.dX + gZ.dX + w * dXdyn;  // of the log posterior

    // Assemble the gradient in a parameter-shaped struct, then pack it (negated).
    SgplvmParams G = p;
    if (cfg_.learnLatent) G.X = dLdX;
    if (sparse(cfg_.approx)) {
        G.audio.inducing = gA.dXu;
        G.visual.inducing = gZ.dXu;
        if (cfg_.sharedInducing) G.audio.inducing += gZ.dXu;
    }
    G.audio.kernel.setParams(gA.dKernel);
    G.audio.logBeta = gA.dLogBeta;
    G.visual.kernel.setParams(gZ.dKernel);
    G.visual.logBeta = gZ.dLogBeta;
    if (cfg_.dynamics) {
        if (sparse(dynamicsApprox(cfg_))) G.dyn.inducing = w * gD.dXu;
        G.dyn.kernel.setParams(w * gD.dKernel);
        G.dyn.logBeta = w * gD.dLogBeta;
    }
    *grad = -pack(G);
    return f;
}

double SgplvmObjective::operator()(const Vec& theta, Vec& grad) const { return evaluate(theta, &grad, nullptr); }

SgplvmObjective::Terms SgplvmObjective::terms(const Vec& theta) const {
    Terms t;
    evaluate(theta, nullptr, &t);
    return t;
}

// ---- Training ----------------------------------------------------------------

SgplvmModel trainSgplvm(const std::vector<Eigen::MatrixXf>& audioSeqs, const std::vector<Eigen::MatrixXf>& visualSeqs,
                        const SgplvmConfig& cfg, const Mat& X0, const SgplvmParams* warmStart,
                        const IterationCallback& callback, std::function<double()> clock,
                        const DataParallel& parallel) {
    cfg.validate();
    keepFreedMemoryForReuse();
    SgplvmModel m;
    m.config = cfg;
    m.data = makeSgplvmData(audioSeqs, visualSeqs);
    const SgplvmData& d = m.data;
    const int N = static_cast<int>(d.Y.rows()), q = cfg.latentDim;
    if (X0.size() && (X0.rows() != N || X0.cols() != q))
        throw std::invalid_argument("SGPLVM: the initial latent points are " + std::to_string(X0.rows()) + " x " +
                                    std::to_string(X0.cols()) + ", the data have " + std::to_string(N) +
                                    " frames and q = " + std::to_string(q));
    if (X0.size() && !X0.allFinite()) throw std::invalid_argument("SGPLVM: the initial latent points contain NaN/Inf");
    if (!cfg.learnLatent && !X0.size())
        throw std::invalid_argument("SGPLVM: a latent held fixed must be given");

    SgplvmParams& p = m.params;
    if (warmStart) {
        p = *warmStart;
    } else {
        Rng rng(cfg.seed);
        const Mat X = X0.size() ? X0 : pcaLatentInit(d.Y, d.Z, q);
        p.audio = observationGp(d.Y, q);
        p.visual = observationGp(d.Z, q);
        if (sparse(cfg.approx)) {
            const int M = std::min(cfg.numInducing, N);
            p.audio.inducing = gatherRows(X, rng.sample(N, M));
            p.visual.inducing = cfg.sharedInducing ? p.audio.inducing : gatherRows(X, rng.sample(N, M));
        }
        if (cfg.dynamics) {
            p.dyn.kernel.addRbf(q, false, 1.0, 1.0).addLinear(q, false, 1.0).addBias(0.1);
            p.dyn.logBeta = -std::log(cfg.dynamicsNoiseVar);
            const int T = static_cast<int>(d.transitions.from.size());
            if (sparse(dynamicsApprox(cfg)) && T > 0) {
                std::vector<int> rows;
                for (int i : rng.sample(T, std::min(cfg.dynamicsInducing, T))) rows.push_back(d.transitions.from[i]);
                p.dyn.inducing = gatherRows(X, rows);
            }
        }
        p.X = X;
    }
    if (X0.size()) p.X = X0;

    // This rank's shard (the whole data when alone), with its rows of the fixed latent points.
    const bool sharded = static_cast<bool>(parallel.sum);
    const Shard shard = sharded ? shardOf(d, parallel.rank, parallel.ranks) : Shard{};
    SgplvmParams shape = p;
    if (sharded) shape.X = p.X.middleRows(shard.firstRow, shard.data.Y.rows());
    const SgplvmObjective obj(sharded ? shard.data : d, cfg, shape, parallel);
    OptimizeOptions o;
    o.maxIterations = cfg.maxIterations;
    o.callback = callback;
    o.clock = clock ? std::move(clock) : [] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    };
    m.optimisation = minimize(guarded(obj), obj.pack(p), o);
    obj.unpack(m.optimisation.x, p);
    m.X = p.X;
    return m;
}

}  // namespace mp::gp

#pragma once
// Training of the shared GP-LVM of Deena & Galata: one latent X (N x q) shared
// by a GP to the audio features Y and a GP to the visual features Z (eq. 8),
// and GPDM dynamics on X within each training sequence (eq. 7). The GPs are
// exact or sparse (DTC/FITC with M inducing points) so N = 30,000 frames is
// affordable. The latent points are either free parameters of the objective
// (the GP-LVM proper, started from PCA of both views or from given points) or
// given and held fixed: the back-constraint X = g(audio) of eqs. 4-5 is an
// encoder network pre-trained natively (src/train) as a regressor through a
// latent bottleneck, and the GPs are then fitted to its output.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "gp/data_parallel.hpp"
#include "gp/dynamics.hpp"
#include "gp/gp_likelihood.hpp"
#include "gp/optimize.hpp"

namespace mp::gp {

struct SgplvmConfig {
    int latentDim = 8;                // q, as in the paper
    Approx approx = Approx::Fitc;     // for both observation GPs
    int numInducing = 200;            // M per observation GP
    bool sharedInducing = false;      // one inducing set for the audio and visual GPs
    bool learnLatent = true;          // false: the latent points are given and held fixed
    // GPDM dynamics; the same approximation as the observation GPs (exact when
    // approx is exact), kernel RBF + linear + bias with a fixed noise variance:
    // learning it lets X shrink without bound (the usual GPDM degeneracy).
    bool dynamics = true;
    int dynamicsInducing = 100;
    double dynamicsNoiseVar = 1e-2;
    bool learnDynamicsNoise = false;
    double dynamicsWeight = 1.0;
    int maxIterations = 200;
    uint64_t seed = 1;

    void validate() const;  // throws std::invalid_argument naming the bad field
};

// One GP of the model: kernel, noise precision (log) and inducing points.
struct GpComponent {
    Kernel kernel;
    double logBeta = 0.0;
    Mat inducing;  // empty for the exact GP
};

// Everything the joint optimisation moves (X only when the latent is learnt).
struct SgplvmParams {
    Mat X;
    GpComponent audio, visual, dyn;
};

// Training data in the form the objective needs.
struct SgplvmData {
    Mat Y, Z;     // centred audio and visual features, N x Dy, N x Dz
    Transitions transitions;
    std::vector<SequenceSpan> spans;
    Eigen::RowVectorXd audioMean, visualMean;
};

SgplvmData makeSgplvmData(const std::vector<Eigen::MatrixXf>& audioSeqs, const std::vector<Eigen::MatrixXf>& visualSeqs);

// The negative log posterior of the parameters on a flat vector, with its
// gradient. With `parallel`, `data` and shape.X are this rank's shard of the
// sequences and the value is all ranks' (the latent held fixed, a sparse GP).
class SgplvmObjective {
public:
    SgplvmObjective(const SgplvmData& data, const SgplvmConfig& cfg, const SgplvmParams& shape,
                    DataParallel parallel = {});
    int numParams() const { return numParams_; }
    Vec pack(const SgplvmParams& p) const;
    void unpack(const Vec& theta, SgplvmParams& p) const;  // p must have the shape given at construction
    double operator()(const Vec& theta, Vec& grad) const;

    struct Terms {
        double audio = 0, visual = 0, dynamics = 0;
    };
    Terms terms(const Vec& theta) const;  // log-likelihood terms (not negated)

private:
    double evaluate(const Vec& theta, Vec* grad, Terms* terms) const;
    double evaluate(const SgplvmParams& p, Vec* grad, Terms* terms) const;
    const SumAcrossRanks* sum() const { return parallel_.sum ? &parallel_.sum : nullptr; }
    const SgplvmData& data_;
    SgplvmConfig cfg_;
    SgplvmParams shape_;
    DataParallel parallel_;
    int numParams_ = 0;
};

struct SgplvmModel {
    SgplvmConfig config;
    SgplvmParams params;
    SgplvmData data;
    Mat X;  // trained latent points, N x q
    OptimizeResult optimisation;
};

// Starts from the latent points `X0` (N x q, the sequences' frames in order;
// empty: PCA of the per-view normalised [Y Z]) and, unless `warmStart` gives
// them, fresh GPs with inducing points drawn from X0; then optimises the GPs
// (and X when cfg.learnLatent) jointly. Seeded: the same inputs and seed give
// a bit-identical model. `callback` sees every accepted iteration; `clock`
// (seconds) enables elapsed/ETA (steady_clock if unset).
// With `parallel` every rank passes all the sequences and the same arguments;
// each evaluates the objective on its share of the sequences (contiguous,
// balanced by frames), and all return the same model. One rank gives the
// model the plain call gives. Data-parallel training needs the latent held
// fixed and a sparse GP, and at least one transition per rank.
SgplvmModel trainSgplvm(const std::vector<Eigen::MatrixXf>& audioSeqs, const std::vector<Eigen::MatrixXf>& visualSeqs,
                        const SgplvmConfig& cfg, const Mat& X0 = {}, const SgplvmParams* warmStart = nullptr,
                        const IterationCallback& callback = {}, std::function<double()> clock = {},
                        const DataParallel& parallel = {});

// PCA initialisation of the latent points (exposed for tests and tools).
Mat pcaLatentInit(const Mat& Y, const Mat& Z, int q);

}  // namespace mp::gp

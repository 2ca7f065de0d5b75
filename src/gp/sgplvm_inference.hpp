#pragma once
// What synthesis needs from a trained SGPLVM, separate from training: GP
// prediction of the visual features from a latent point (eq. 10), the
// test-time objective of eq. 9 with its gradient and a refinement of latent
// points, and the HMM/Viterbi initialisation (SGPLVM B). The back-constraint
// (SGPLVM A's initialisation) is the model's encoder network (src/nn). Per-frame calls reuse internal scratch and do
// not allocate; an instance is not safe to share between threads.
#include <string>

#include "gp/optimize.hpp"
#include "gp/predictor.hpp"

namespace mp::io {
class Container;
}

namespace mp::gp {

struct SgplvmModel;

class SgplvmInference {
public:
    // Bound on a loaded model's Viterbi states (K x K transitions).
    static constexpr int kMaxStates = 2048;
    // numStates training latent points (a seeded random subset) become the
    // Viterbi states.
    static SgplvmInference fromModel(const SgplvmModel& model, int numStates = 300);
    void save(io::Container& c, const std::string& prefix = "gp/") const;
    static SgplvmInference load(const io::Container& c, const std::string& prefix = "gp/");

    int latentDim() const { return visual_.inputDim(); }
    int audioDim() const { return audio_.outputDim(); }
    int visualDim() const { return visual_.outputDim(); }
    bool hasDynamics() const { return hasDynamics_; }
    const GpPredictor& audioGp() const { return audio_; }
    const GpPredictor& visualGp() const { return visual_; }
    const GpPredictor& dynamicsGp() const { return dyn_; }
    const Mat& states() const { return states_; }

    // Visual features predicted at latent point x; returns the predictive
    // variance when asked for (otherwise -1: the mean alone is O(M (q + Dz))).
    double predictVisual(const ConstRowRef& x, RowRef z, bool withVariance = false) const;
    double predictAudio(const ConstRowRef& x, RowRef y, bool withVariance = false) const;

    // Eq. 9: sum_t log N(y*_t | mu_Y(x_t), s_Y^2(x_t) I) + sum_t log N(x_t | mu_dyn(x_{t-1}), s_dyn^2 I)
    // for latent rows X (T x q) and audio rows Ystar (T x Dy). `prev`, if given,
    // is a fixed latent point just before X (streaming). grad (T x q) if non-null.
    double testLogDensity(const Mat& X, const Mat& Ystar, const Eigen::RowVectorXd* prev, Mat* grad) const;

    // SGPLVM B: Viterbi over the states; transitions from the dynamics GP's
    // predictive density, emissions from the audio GP's. Returns T x q.
    Mat viterbiInit(const Mat& Ystar) const;

private:
    void prepare();  // scratch and Viterbi tables from the stored parts
    void checkRows(const Mat& X, const Mat& Ystar) const;

    GpPredictor audio_, visual_, dyn_;
    Mat states_;
    bool hasDynamics_ = false;
    // Derived at prepare().
    Mat logTrans_, stateAudioMean_;
    Vec stateAudioVar_;
    mutable PredictorWorkspace wsAudio_, wsVisual_, wsDyn_;
    mutable Eigen::RowVectorXd rowScratch_;
};

// Refines latent points by a fixed number of SCG iterations on eq. 9.
// Sized once for T frames; refine() then allocates nothing.
class LatentRefiner {
public:
    LatentRefiner(const SgplvmInference& model, int frames);
    LatentRefiner(const LatentRefiner&) = delete;  // the objective points at this instance
    LatentRefiner& operator=(const LatentRefiner&) = delete;
    // X (frames x q) is updated in place; returns the final log density.
    double refine(const Mat& Ystar, Mat& X, int iterations, const Eigen::RowVectorXd* prev = nullptr);

private:
    const SgplvmInference& model_;
    int frames_;
    ScgSolver solver_;
    Vec theta_;
    Mat X_, grad_;
    const Mat* ystar_ = nullptr;
    const Eigen::RowVectorXd* prev_ = nullptr;
    Objective objective_;
};

}  // namespace mp::gp

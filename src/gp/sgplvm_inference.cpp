#include "gp/sgplvm_inference.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/random.hpp"
#include "gp/sgplvm.hpp"
#include "io/checked.hpp"
#include "stats/hmm.hpp"

namespace mp::gp {

namespace {
constexpr double kLog2Pi = 1.8378770664093454836;
// Keeps the Viterbi state subset independent of the other uses of the seed.
constexpr uint64_t kStateSeedSalt = 0x5747a7e5ull;
}  // namespace

SgplvmInference SgplvmInference::fromModel(const SgplvmModel& m, int numStates) {
    if (numStates < 1) throw std::invalid_argument("SgplvmInference: numStates must be >= 1");
    const SgplvmData& d = m.data;
    const SgplvmParams& p = m.params;
    const SgplvmConfig& cfg = m.config;
    if (m.X.rows() != d.Y.rows() || m.X.cols() != cfg.latentDim)
        throw std::invalid_argument("SgplvmInference: the model has no trained latent points");
    SgplvmInference inf;
    inf.audio_ = GpPredictor::make(p.audio.kernel, p.audio.logBeta, m.X, d.Y, cfg.approx, p.audio.inducing, d.audioMean);
    inf.visual_ =
        GpPredictor::make(p.visual.kernel, p.visual.logBeta, m.X, d.Z, cfg.approx, p.visual.inducing, d.visualMean);
    inf.hasDynamics_ = cfg.dynamics && !d.transitions.from.empty();
    if (inf.hasDynamics_)
        inf.dyn_ = GpPredictor::make(p.dyn.kernel, p.dyn.logBeta, gatherRows(m.X, d.transitions.from),
                                     gatherRows(m.X, d.transitions.to), cfg.approx, p.dyn.inducing,
                                     Eigen::RowVectorXd::Zero(cfg.latentDim));
    const int N = static_cast<int>(m.X.rows());
    Rng rng(cfg.seed ^ kStateSeedSalt);
    inf.states_ = gatherRows(m.X, rng.sample(N, std::min(numStates, N)));
    inf.prepare();
    return inf;
}

void SgplvmInference::prepare() {
    wsAudio_.resize(audio_);
    wsVisual_.resize(visual_);
    const Eigen::Index K = states_.rows();
    stateAudioMean_.resize(K, audioDim());
    stateAudioVar_.resize(K);
    for (Eigen::Index j = 0; j < K; ++j) stateAudioVar_[j] = gpPredict(audio_, states_.row(j), stateAudioMean_.row(j), wsAudio_);
    // Finite parameters can still overflow (a huge variance times a huge
    // weight): the predictions at the model's own states must be finite.
    if (!stateAudioMean_.allFinite() || !stateAudioVar_.allFinite())
        throw io::FormatError("SGPLVM: the audio GP predicts non-finite values at the model's own states");
    {
        Eigen::RowVectorXd z(visualDim());
        for (Eigen::Index j = 0; j < K; ++j) {
            gpPredict(visual_, states_.row(j), z, wsVisual_, /*withVariance=*/false);
            if (!z.allFinite() ||
                !(z.array().abs() < double(std::numeric_limits<float>::max())).all())
                throw io::FormatError("SGPLVM: the visual GP predicts non-finite values at the model's own state " +
                                      std::to_string(j));
        }
    }
    logTrans_ = Mat::Zero(K, K);
    if (!hasDynamics_) return;
    wsDyn_.resize(dyn_);
    rowScratch_.resize(latentDim());
    const double q = latentDim();
    for (Eigen::Index i = 0; i < K; ++i) {
        const double var = gpPredict(dyn_, states_.row(i), rowScratch_, wsDyn_);
        logTrans_.row(i) = (-0.5 * q * (kLog2Pi + std::log(var)) -
                            0.5 / var * (states_.rowwise() - rowScratch_).rowwise().squaredNorm().array())
                               .transpose();
    }
    if (!logTrans_.allFinite())
        throw io::FormatError("SGPLVM: the dynamics GP gives non-finite transitions between the model's states");
}

void SgplvmInference::checkRows(const Mat& X, const Mat& Ystar) const {
    if (X.rows() != Ystar.rows() || X.cols() != latentDim() || Ystar.cols() != audioDim())
        throw std::invalid_argument("SgplvmInference: latent (" + std::to_string(X.rows()) + " x " +
                                    std::to_string(X.cols()) + ") and audio (" + std::to_string(Ystar.rows()) + " x " +
                                    std::to_string(Ystar.cols()) + ") do not match the model (q = " +
                                    std::to_string(latentDim()) + ", audio dim = " + std::to_string(audioDim()) + ")");
}

double SgplvmInference::predictVisual(const ConstRowRef& x, RowRef z, bool withVariance) const {
    return gpPredict(visual_, x, z, wsVisual_, withVariance);
}

double SgplvmInference::predictAudio(const ConstRowRef& x, RowRef y, bool withVariance) const {
    return gpPredict(audio_, x, y, wsAudio_, withVariance);
}

double SgplvmInference::testLogDensity(const Mat& X, const Mat& Ystar, const Eigen::RowVectorXd* prev, Mat* grad) const {
    checkRows(X, Ystar);
    if (prev && prev->size() != latentDim()) throw std::invalid_argument("SgplvmInference: prev has the wrong size");
    const Eigen::Index T = X.rows();
    if (grad) grad->setZero(T, latentDim());
    double L = 0.0;
    for (Eigen::Index t = 0; t < T; ++t) {
        if (grad) {
            RowRef dx = grad->row(t);
            L += gpPredictiveLogDensity(audio_, X.row(t), Ystar.row(t), &dx, nullptr, wsAudio_);
        } else {
            L += gpPredictiveLogDensity(audio_, X.row(t), Ystar.row(t), nullptr, nullptr, wsAudio_);
        }
    }
    if (!hasDynamics_) return L;
    for (Eigen::Index t = 0; t < T; ++t) {
        if (t == 0 && !prev) continue;  // the first point has no predecessor
        const ConstRowRef from = t == 0 ? ConstRowRef(*prev) : ConstRowRef(X.row(t - 1));
        if (grad) {
            RowRef dy = grad->row(t);
            if (t > 0) {
                RowRef dx = grad->row(t - 1);
                L += gpPredictiveLogDensity(dyn_, from, X.row(t), &dx, &dy, wsDyn_);
            } else {
                L += gpPredictiveLogDensity(dyn_, from, X.row(t), nullptr, &dy, wsDyn_);
            }
        } else {
            L += gpPredictiveLogDensity(dyn_, from, X.row(t), nullptr, nullptr, wsDyn_);
        }
    }
    return L;
}

Mat SgplvmInference::viterbiInit(const Mat& Ystar) const {
    if (Ystar.cols() != audioDim())
        throw std::invalid_argument("SgplvmInference::viterbiInit: audio has " + std::to_string(Ystar.cols()) +
                                    " columns, the model expects " + std::to_string(audioDim()));
    // |y - mu|^2 = |y|^2 + |mu|^2 - 2 y.mu for all frames x states at once.
    Mat d2 = -2.0 * Ystar * stateAudioMean_.transpose();
    const Vec yn = Ystar.rowwise().squaredNorm(), mn = stateAudioMean_.rowwise().squaredNorm();
    d2.colwise() += yn;
    d2.rowwise() += mn.transpose();
    const double D = audioDim();
    const Eigen::RowVectorXd var = stateAudioVar_.transpose();
    const Eigen::RowVectorXd logNorm = -0.5 * D * (kLog2Pi + var.array().log());
    Mat logEmit = -0.5 * (d2.array().rowwise() / var.array()).matrix();
    logEmit.rowwise() += logNorm;
    const std::vector<int> path = stats::viterbi(logEmit, logTrans_, Vec::Zero(states_.rows()));
    return gatherRows(states_, path);
}

void SgplvmInference::save(io::Container& c, const std::string& prefix) const {
    c.putInts(prefix + "dynamics", {hasDynamics_ ? 1 : 0});
    audio_.save(c, prefix + "audio/");
    visual_.save(c, prefix + "visual/");
    if (hasDynamics_) dyn_.save(c, prefix + "dynamics/");
    c.putMatrix(prefix + "states", states_.cast<float>());
}

SgplvmInference SgplvmInference::load(const io::Container& c, const std::string& prefix) {
    const io::Fields f(c, prefix);
    const int32_t dynamics = f.ints("dynamics", io::Extent::exactly(1, "one flag"), {}, 0, 1)[0];
    SgplvmInference inf;
    inf.hasDynamics_ = dynamics != 0;
    inf.audio_ = GpPredictor::load(c, prefix + "audio/");
    inf.visual_ = GpPredictor::load(c, prefix + "visual/");
    const int q = inf.visual_.inputDim();
    auto fail = [&](const std::string& what) { return io::FormatError("SGPLVM '" + prefix + "': " + what); };
    if (inf.audio_.inputDim() != q) throw fail("audio and visual GPs disagree on the latent dimension");
    if (inf.hasDynamics_) {
        inf.dyn_ = GpPredictor::load(c, prefix + "dynamics/");
        if (inf.dyn_.inputDim() != q || inf.dyn_.outputDim() != q) throw fail("dynamics GP is not q -> q");
    }
    const Eigen::MatrixXf states =
        f.matrix("states", io::Extent::between(1, kMaxStates), io::Extent::exactly(q, "the latent dimension"));
    inf.states_ = states.cast<double>();
    inf.prepare();
    return inf;
}

// ---- Refinement ----------------------------------------------------------------

LatentRefiner::LatentRefiner(const SgplvmInference& model, int frames)
    : model_(model),
      frames_(frames),
      solver_(frames * model.latentDim()),
      theta_(frames * model.latentDim()),
      X_(frames, model.latentDim()),
      grad_(frames, model.latentDim()) {
    if (frames < 1) throw std::invalid_argument("LatentRefiner: frames must be >= 1");
    objective_ = [this](const Vec& theta, Vec& g) {
        X_ = Eigen::Map<const Mat>(theta.data(), frames_, X_.cols());
        const double L = model_.testLogDensity(X_, *ystar_, prev_, &grad_);
        Eigen::Map<Mat>(g.data(), frames_, X_.cols()) = -grad_;
        return -L;
    };
}

double LatentRefiner::refine(const Mat& Ystar, Mat& X, int iterations, const Eigen::RowVectorXd* prev) {
    if (X.rows() != frames_ || X.cols() != model_.latentDim() || Ystar.rows() != frames_)
        throw std::invalid_argument("LatentRefiner: expected " + std::to_string(frames_) + " frames");
    ystar_ = &Ystar;
    prev_ = prev;
    theta_ = Eigen::Map<const Vec>(X.data(), theta_.size());
    OptimizeOptions opt;
    opt.maxIterations = iterations;
    const double f = solver_.run(objective_, theta_, opt);
    X = Eigen::Map<const Mat>(theta_.data(), frames_, X.cols());
    return -f;
}

}  // namespace mp::gp

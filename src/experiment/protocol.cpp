#include "experiment/protocol.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "aam/shape.hpp"
#include "eval/model_selection.hpp"
#include "eval/frame_rate_adapters.hpp"
#include "experiment/model_method.hpp"
#include "learn/regressors.hpp"
#include "stats/significance.hpp"
#include "synth/front_end.hpp"
#include "train/training_clips.hpp"

namespace mp::experiment {

using eval::AudioToVisual;
using eval::EvalSequence;
using eval::evaluateMethod;
using eval::LandmarkReconstruction;
using eval::MethodScores;
using eval::scoreMethod;
using eval::standardMethods;
using eval::ValidatedModel;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Protocol name -> name() of the method in standardMethods().
const std::vector<std::pair<std::string, std::string>>& baselineNames() {
    static const std::vector<std::pair<std::string, std::string>> names = {
        {"voice-puppetry", "voice-puppetry"}, {"mean", "mean-face"},          {"energy", "energy-regression"},
        {"ridge", "ridge-regression"},        {"knn", "nearest-neighbour"}};
    return names;
}

bool isSgplvm(const std::string& name) { return name == "sgplvm-a" || name == "sgplvm-b" || name == "sgplvm-bc"; }

const AudioToVisual& innermost(const AudioToVisual& method) {
    if (const auto* v = dynamic_cast<const eval::VideoRateMethod*>(&method)) return v->inner();
    if (const auto* e = dynamic_cast<const eval::EncoderRateMethod*>(&method)) return e->inner();
    return method;
}

// What a run's notes say of a trained method: its validated setting, or a
// neural network's training.
std::string trainingNote(const AudioToVisual& adapted) {
    const AudioToVisual& method = innermost(adapted);
    if (const auto* v = dynamic_cast<const ValidatedModel*>(&method)) return v->chosenLabel();
    if (const auto* n = dynamic_cast<const learn::NeuralRegressor*>(&method)) {
        const learn::TrainResult& t = n->training();
        return "best epoch " + std::to_string(t.bestEpoch) + " of " + std::to_string(t.history.size()) + ", " +
               std::to_string(n->network().parameterCount()) + " weights, trained in " +
               std::to_string(int(t.seconds)) + " s";
    }
    return {};
}

Eigen::MatrixXd toDouble(const Eigen::MatrixXf& m) { return m.cast<double>(); }

Scores scoresOf(const MethodScores& s) { return {s.rmsAam, s.lmdPx, s.mouthCorr, s.rmsDelta}; }

Json matrixJson(const Eigen::MatrixXd& m) {
    Json rows = Json::array();
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
        Json row = Json::array();
        for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
        rows.push_back(std::move(row));
    }
    return rows;
}

Eigen::MatrixXd matrixFromJson(const Json& j) {
    const size_t rows = j.size(), cols = rows ? j.at(0).size() : 0;
    Eigen::MatrixXd m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    for (size_t r = 0; r < rows; ++r) {
        if (j.at(r).size() != cols) throw std::runtime_error("ragged matrix in a run record");
        for (size_t c = 0; c < cols; ++c) m(Eigen::Index(r), Eigen::Index(c)) = numberOf(j.at(r).at(c));
    }
    return m;
}

Json scoresListJson(const std::vector<std::pair<std::string, Scores>>& list) {
    Json o = Json::object();
    for (const auto& [name, s] : list) o[name] = s.toJson();
    return o;
}

std::vector<std::pair<std::string, Scores>> scoresListFromJson(const Json& j) {
    std::vector<std::pair<std::string, Scores>> out;
    for (const auto& [name, s] : j.items()) out.emplace_back(name, Scores::fromJson(s));
    return out;
}

// Mean and sample standard deviation of the finite values.
Json meanStd(const std::vector<double>& values) {
    std::vector<double> v;
    for (double x : values)
        if (std::isfinite(x)) v.push_back(x);
    double mean = kNaN, sd = kNaN;
    if (!v.empty()) {
        mean = 0;
        for (double x : v) mean += x;
        mean /= double(v.size());
    }
    if (v.size() >= 2) {
        double ss = 0;
        for (double x : v) ss += (x - mean) * (x - mean);
        sd = std::sqrt(ss / double(v.size() - 1));
    }
    return Json::object({{"mean", mean}, {"std", sd}, {"n", int(v.size())}});
}

// Paired tests on the runs where both values are finite; null p-values with fewer than 2 pairs.
Json pairedTests(const std::vector<double>& a, const std::vector<double>& b) {
    std::vector<double> x, y;
    for (size_t i = 0; i < a.size(); ++i)
        if (std::isfinite(a[i]) && std::isfinite(b[i])) x.push_back(a[i]), y.push_back(b[i]);
    Json o = Json::object({{"pairs", int(x.size())}});
    if (x.size() < 2) {
        o["mean_difference"] = x.empty() ? kNaN : x[0] - y[0];
        o["t_test_p"] = nullptr;
        o["wilcoxon_p"] = nullptr;
        return o;
    }
    const stats::PairedTest t = stats::pairedTTest(x, y), w = stats::wilcoxonSignedRank(x, y);
    o["mean_difference"] = t.meanDifference;
    o["t"] = t.statistic;
    o["t_test_p"] = t.pTwoSided;
    o["wilcoxon_w_plus"] = w.statistic;
    o["wilcoxon_p"] = w.pTwoSided;
    return o;
}

}  // namespace

std::map<std::string, std::unique_ptr<AudioToVisual>> comparisonBaselines(uint64_t seed, const synth::FrameRates& rates,
                                                                           int minSegment) {
    std::map<std::string, std::unique_ptr<AudioToVisual>> byName;
    for (auto& m : standardMethods(seed)) {
        const std::string name = m->name();
        for (const auto& [protocolName, methodName] : baselineNames())
            if (name == methodName)
                byName[protocolName] = std::make_unique<eval::VideoRateMethod>(std::move(m), rates, minSegment);
    }
    byName["mlp"] = std::make_unique<eval::EncoderRateMethod>(
        std::make_unique<learn::NeuralRegressor>(learn::mlpOptions(rates, seed)), rates);
    byName["tcn"] = std::make_unique<eval::EncoderRateMethod>(
        std::make_unique<learn::NeuralRegressor>(learn::tcnOptions(rates, seed)), rates);
    return byName;
}


const std::vector<std::string>& protocolMethodNames() {
    static const std::vector<std::string> names = {"sgplvm-a", "sgplvm-b", "sgplvm-bc", "voice-puppetry", "mean",
                                                   "energy",   "ridge",    "knn",       "mlp",            "tcn"};
    return names;
}

const std::vector<std::string>& protocolMetricNames() {
    static const std::vector<std::string> names = {"rms_aam", "lmd_px", "mouth_corr", "rms_delta"};
    return names;
}

void ProtocolConfig::validate() const {
    if (runs < 1) throw std::invalid_argument("the protocol needs at least one run");
    if (trainCount < 2) throw std::invalid_argument("the protocol needs at least 2 training clips (validation)");
    if (testCount < 1) throw std::invalid_argument("the protocol needs at least one test clip");
    if (methods.empty()) throw std::invalid_argument("no methods to evaluate");
    for (size_t i = 0; i < methods.size(); ++i) {
        const auto& all = protocolMethodNames();
        if (std::find(all.begin(), all.end(), methods[i]) == all.end()) {
            std::string known;
            for (const auto& n : all) known += (known.empty() ? "" : ", ") + n;
            throw std::invalid_argument("unknown method '" + methods[i] + "' (known: " + known + ")");
        }
        if (std::find(methods.begin(), methods.begin() + long(i), methods[i]) != methods.begin() + long(i))
            throw std::invalid_argument("method '" + methods[i] + "' is listed twice");
    }
    if (refineIterations < 0) throw std::invalid_argument("refinement iterations must be >= 0");
    sgplvm.validate();
}

Json ProtocolConfig::toJson() const {
    const gp::SgplvmConfig& g = sgplvm.sgplvm;
    const train::TrainOptions& t = sgplvm;
    Json sg = Json::object({{"latent_dim", g.latentDim},
                            {"approx", gp::approxName(g.approx)},
                            {"inducing", g.numInducing},
                            {"dynamics", g.dynamics},
                            {"dynamics_inducing", g.dynamicsInducing},
                            {"iterations", g.maxIterations},
                            {"hmm_states", t.hmmStates},
                            {"min_segment", t.minSegment},
                            {"refine_iterations", refineIterations}});
    sg["encoder"] = Json::object({{"channels", t.channels},
                                  {"blocks", t.blocks},
                                  {"kernel", t.kernel},
                                  {"future", t.future},
                                  {"epochs", t.epochs},
                                  {"dropout", t.dropout},
                                  {"weight_decay", t.weightDecay},
                                  {"vtlp_warps", t.vtlpWarps}});
    return Json::object({{"runs", runs},
                         {"train", trainCount},
                         {"test", testCount},
                         {"seed", seed},
                         {"methods", methods},
                         {"sgplvm", std::move(sg)}});
}

std::vector<std::string> evaluableClips(const io::Corpus& corpus, int minSegment) {
    std::vector<std::string> ids;
    for (const auto& c : corpus.clips) {
        if (c.aam.rows() != c.frames()) continue;
        int run = 0, longest = 0;
        for (uint8_t u : c.usable) longest = std::max(longest, run = u ? run + 1 : 0);
        if (longest >= minSegment) ids.push_back(c.id);
    }
    return ids;
}

std::vector<RunSplit> protocolSplits(const std::vector<std::string>& clips, const ProtocolConfig& config) {
    std::vector<RunSplit> splits;
    for (int r = 0; r < config.runs; ++r) {
        RunSplit s;
        s.index = r;
        s.seed = config.seed + uint64_t(r);
        const eval::TrainTestSplit idx =
            eval::repeatedRandomSplits(clips.size(), 1, config.trainCount, config.testCount, s.seed)[0];
        for (size_t i : idx.train) s.train.push_back(clips[i]);
        for (size_t i : idx.test) s.test.push_back(clips[i]);
        splits.push_back(std::move(s));
    }
    return splits;
}

double Scores::metric(const std::string& name) const {
    if (name == "rms_aam") return rmsAam;
    if (name == "lmd_px") return lmdPx;
    if (name == "mouth_corr") return mouthCorr;
    if (name == "rms_delta") return rmsDelta;
    throw std::invalid_argument("unknown metric '" + name + "'");
}

Json Scores::toJson() const {
    return Json::object({{"rms_aam", rmsAam}, {"lmd_px", lmdPx}, {"mouth_corr", mouthCorr}, {"rms_delta", rmsDelta}});
}

Scores Scores::fromJson(const Json& j) {
    return {numberOf(j.at("rms_aam")), numberOf(j.at("lmd_px")), numberOf(j.at("mouth_corr")),
            numberOf(j.at("rms_delta"))};
}

const Scores* RunResult::find(const std::string& method) const {
    for (const auto& [name, s] : methods)
        if (name == method) return &s;
    return nullptr;
}

Json RunResult::resultsEntry() const {
    return Json::object({{"seed", split.seed},
                         {"train", split.train},
                         {"test", split.test},
                         {"methods", scoresListJson(methods)}});
}

Json RunResult::toJson() const {
    Json j = resultsEntry();
    j["index"] = split.index;
    j["notes"] = Json::object();
    for (const auto& [k, v] : notes) j["notes"][k] = v;
    Json ex = Json::object({{"clip", exampleClip}});
    ex["predicted_aam"] = Json::object();
    for (const auto& [name, m] : examplePredictions) ex["predicted_aam"][name] = matrixJson(m);
    j["example"] = std::move(ex);
    if (!strangers.empty()) j["strangers"] = scoresListJson(strangers);
    return j;
}

RunResult RunResult::fromJson(const Json& j) {
    RunResult r;
    r.split.index = j.at("index").get<int>();
    r.split.seed = j.at("seed").get<uint64_t>();
    r.split.train = j.at("train").get<std::vector<std::string>>();
    r.split.test = j.at("test").get<std::vector<std::string>>();
    r.methods = scoresListFromJson(j.at("methods"));
    for (const auto& [k, v] : j.at("notes").items()) r.notes[k] = v.get<std::string>();
    const Json& ex = j.at("example");
    r.exampleClip = ex.at("clip").get<std::string>();
    for (const auto& [name, m] : ex.at("predicted_aam").items()) r.examplePredictions[name] = matrixFromJson(m);
    if (j.contains("strangers")) r.strangers = scoresListFromJson(j.at("strangers"));
    return r;
}

EvalSequence evalSequenceOf(const train::TrainingClip& clip, const synth::FrontEndConfig& front,
                            const aam::AamModel& aam) {
    const train::AudioTrack& own = clip.audio.front();
    const Eigen::MatrixXf frames = synth::frontEndFeatures(front, own.samples.data(), own.samples.size(), own.sampleRate);
    const synth::FrameRates rates = synth::FrameRates::of(front.fbank, synth::Model::kVideoFps);
    EvalSequence s;
    s.audio = toDouble(synth::packPerVideoFrame(frames, rates, clip.aam.rows()));
    s.visual = toDouble(clip.aam);
    s.usable.resize(size_t(clip.aam.rows()));
    // Predicted landmarks come at the AAM's reference pose; the tracked ones
    // are brought there too (similarity alignment per frame), so that LMD
    // measures the face's shape, not the head's motion.
    s.landmarks = toDouble(clip.landmarks);
    for (Eigen::Index t = 0; t < clip.aam.rows(); ++t) {
        s.usable[size_t(t)] = clip.aam.row(t).allFinite();
        if (!s.usable[size_t(t)]) continue;
        const aam::Shape tracked = clip.landmarks.row(t).transpose();
        s.landmarks.row(t) = aam::alignSimilarity(tracked, aam.meanShape()).apply(tracked).cast<double>().transpose();
    }
    return s;
}

RunResult runSplit(const RunSplit& split, const io::Corpus& corpus, const aam::AamModel& aam,
                   const ProtocolConfig& config, const io::Corpus* strangers, const RunHooks& hooks) {
    config.validate();
    const std::vector<train::TrainingClip> trainClips = train::loadTrainingClips(corpus, split.train, {}),
                                           testClips = train::loadTrainingClips(corpus, split.test, {});
    // The front end's normaliser from this run's training clips only.
    const synth::FrontEndConfig front = train::frontEndOf(trainClips);
    const synth::FrameRates rates = synth::FrameRates::of(front.fbank, synth::Model::kVideoFps);
    std::vector<EvalSequence> train, test, strangerSeqs;
    for (const auto& c : trainClips) train.push_back(evalSequenceOf(c, front, aam));
    for (const auto& c : testClips) test.push_back(evalSequenceOf(c, front, aam));
    if (strangers) {
        std::vector<std::string> ids;
        for (const auto& c : strangers->clips) ids.push_back(c.id);
        for (const auto& c : train::loadTrainingClips(*strangers, ids, {})) strangerSeqs.push_back(evalSequenceOf(c, front, aam));
    }
    const LandmarkReconstruction reconstruct = [&aam](const Eigen::VectorXf& c) { return aam.shapeFromParams(c); };

    RunResult result;
    result.split = split;
    result.exampleClip = split.test.front();
    auto keep = [&](const std::string& name, const AudioToVisual& method, const MethodScores& s) {
        result.methods.emplace_back(name, scoresOf(s));
        result.examplePredictions[name] = s.predicted.front();
        if (!strangerSeqs.empty())
            result.strangers.emplace_back(name, scoresOf(scoreMethod(method, strangerSeqs, reconstruct)));
        if (hooks.onMethodDone) hooks.onMethodDone(name);
    };

    std::unique_ptr<ModelMethod> model;  // one trained model serves every SGPLVM variant
    auto others = comparisonBaselines(split.seed, rates, config.sgplvm.minSegment);
    for (const auto& name : config.methods) {
        if (isSgplvm(name)) {
            if (!model) {
                train::TrainOptions options = config.sgplvm;
                options.seed = split.seed;
                options.sgplvm.seed = split.seed;
                options.threads = 1;  // runs go in parallel
                train::TrainProgress progress;
                progress.sgplvmIteration = hooks.onSgplvmIteration;
                const auto start = std::chrono::steady_clock::now();
                synth::Model m = train::trainModel(trainClips, aam, options, progress);
                const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
                result.notes["sgplvm"] = "trained in " + std::to_string(int(seconds)) + " s on " +
                                         m.info.at("training_frames") + " frames, encoder best epoch " +
                                         m.info.at("encoder_best_epoch") + ", final objective " +
                                         m.info.at("final_objective");
                model = std::make_unique<ModelMethod>(std::move(m));
            }
            if (name == "sgplvm-b")
                model->setVariant(name, synth::LatentInit::Hmm, config.refineIterations);
            else
                model->setVariant(name, synth::LatentInit::BackConstraint,
                                  name == "sgplvm-bc" ? 0 : config.refineIterations);
            keep(name, *model, scoreMethod(*model, test, reconstruct));
            continue;
        }
        AudioToVisual& method = *others.at(name);
        const MethodScores s = evaluateMethod(method, train, test, reconstruct);
        if (const std::string note = trainingNote(method); !note.empty()) result.notes[name] = note;
        keep(name, method, s);
    }
    return result;
}

Json summarize(const std::vector<RunResult>& runs, const ProtocolConfig& config) {
    Json methods = Json::object(), tests = Json::object();
    auto series = [&](const std::string& method, const std::string& metric) {
        std::vector<double> v;
        for (const auto& r : runs) {
            const Scores* s = r.find(method);
            v.push_back(s ? s->metric(metric) : kNaN);
        }
        return v;
    };
    for (const auto& m : config.methods) {
        Json perMetric = Json::object();
        for (const auto& metric : protocolMetricNames()) perMetric[metric] = meanStd(series(m, metric));
        methods[m] = std::move(perMetric);
    }
    for (const auto& a : config.methods) {
        if (!isSgplvm(a)) continue;
        for (const auto& b : config.methods) {
            if (b == a || tests.contains(b + " vs " + a)) continue;
            Json perMetric = Json::object();
            for (const auto& metric : protocolMetricNames())
                perMetric[metric] = pairedTests(series(a, metric), series(b, metric));
            tests[a + " vs " + b] = std::move(perMetric);
        }
    }
    Json summary = Json::object({{"runs_finished", int(runs.size())},
                                 {"protocol", config.toJson()},
                                 {"methods", std::move(methods)},
                                 {"paired_tests", std::move(tests)}});
    for (const auto& r : runs)
        if (!r.strangers.empty()) {
            summary["strangers"] =
                Json::object({{"models_of_run", r.split.index}, {"methods", scoresListJson(r.strangers)}});
            break;
        }
    return summary;
}

Json resultsJson(const std::vector<RunResult>& runs, const ProtocolConfig& config) {
    Json list = Json::array();
    for (const auto& r : runs) list.push_back(r.resultsEntry());
    return Json::object({{"runs", std::move(list)}, {"summary", summarize(runs, config)}});
}

}  // namespace mp::experiment

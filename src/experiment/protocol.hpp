#pragma once
// The paper's evaluation protocol on a corpus (sec. 4.3): repeated random
// subsampling of disjoint training and test clips; every method trained on
// the same training clips and scored on the same test clips (evaluate.hpp);
// the audio of every method is the raw corpus MFCC through the running CMVN
// The audio of every method is the clips' own recordings through the model
// file's front end (log-mel frames every 10 ms, the running CMVN's prior from
// that run's training clips), packed one row per video frame; each method
// reads them at its own rate (eval/frame_rate_adapters.hpp). Runs are independent, so they run in parallel, and each
// finished run is kept in its own file so that an interrupted evaluation
// resumes where it stopped.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "aam/model.hpp"
#include "eval/evaluate.hpp"
#include "experiment/json.hpp"
#include "io/corpus.hpp"
#include "synth/synthesizer.hpp"
#include "train/train_model.hpp"
#include "train/training_clips.hpp"

namespace mp::experiment {

// Methods of the comparison by their protocol names: sgplvm-a, sgplvm-b
// (the paper's two initialisations, each refined), sgplvm-bc (the
// back-constraint alone, no refinement), voice-puppetry, mean, energy, ridge,
// knn, mlp and tcn (learn/regressors.hpp: at most 2 future frames).
const std::vector<std::string>& protocolMethodNames();
// Every method of the comparison but the SGPLVM's variants, by protocol name:
// the paper's 25 Hz baselines (their settings chosen on validation) on the
// video-rate audio, trained on runs of at least minSegment usable frames;
// the neural ones at the encoder's rate on whole clips.
std::map<std::string, std::unique_ptr<eval::AudioToVisual>> comparisonBaselines(uint64_t seed,
                                                                                const synth::FrameRates& rates,
                                                                                int minSegment);
// The four scores of every method (evaluate.hpp), as named in results.json.
const std::vector<std::string>& protocolMetricNames();  // rms_aam, lmd_px, mouth_corr, rms_delta

struct ProtocolConfig {
    int runs = 10;
    size_t trainCount = 50, testCount = 20;
    uint64_t seed = 1;  // run r uses seed + r for its split and every method's own randomness
    std::vector<std::string> methods = protocolMethodNames();
    train::TrainOptions sgplvm;   // the model file's training (encoder and SGPLVM); its variants share one model per run
    int refineIterations = 20;    // eq. 9 refinement at synthesis
    void validate() const;        // throws std::invalid_argument naming the problem
    Json toJson() const;      // the settings, for results.json
};

// Clips that can take part: AAM parameters present and at least one
// training segment of sgplvm.minSegment usable frames. Corpus order.
std::vector<std::string> evaluableClips(const io::Corpus& corpus, int minSegment);

struct RunSplit {
    int index = 0;
    uint64_t seed = 0;
    std::vector<std::string> train, test;  // clip ids, disjoint
};
// Run r draws its clips with seed + r alone, so any run can be redone from its seed.
std::vector<RunSplit> protocolSplits(const std::vector<std::string>& clips, const ProtocolConfig& config);

struct Scores {
    double rmsAam = 0, lmdPx = 0, mouthCorr = 0, rmsDelta = 0;  // NaN where undefined
    double metric(const std::string& name) const;               // by protocolMetricNames() name
    Json toJson() const;
    static Scores fromJson(const Json& j);
};

struct RunResult {
    RunSplit split;
    std::vector<std::pair<std::string, Scores>> methods;  // in ProtocolConfig::methods order
    std::map<std::string, std::string> notes;  // per method: setting chosen on validation, training time
    // The first test clip's predicted AAM parameters per method (figures of the report).
    std::string exampleClip;
    std::map<std::string, Eigen::MatrixXd> examplePredictions;
    // Run 0 only, with a strangers corpus: the same scores on the strangers' clips.
    std::vector<std::pair<std::string, Scores>> strangers;

    const Scores* find(const std::string& method) const;
    Json toJson() const;  // the run record kept under OUT/runs/
    static RunResult fromJson(const Json& j);
    Json resultsEntry() const;  // {"seed", "train", "test", "methods"} of results.json
};

// Progress of one run: after each method, and every SGPLVM training iteration.
struct RunHooks {
    std::function<void(const std::string& method)> onMethodDone;
    gp::IterationCallback onSgplvmIteration;
};

// Trains and scores every configured method on one split. `strangers`
// (optional) are scored by the same trained methods.
RunResult runSplit(const RunSplit& split, const io::Corpus& corpus, const aam::AamModel& aam,
                   const ProtocolConfig& config, const io::Corpus* strangers, const RunHooks& hooks = {});

// Mean and standard deviation (n - 1) over runs of each method's metrics and
// paired tests (t-test, Wilcoxon signed-rank) of each SGPLVM variant against
// every other method (A against B once), per metric; with the run-0
// strangers' scores.
Json summarize(const std::vector<RunResult>& runs, const ProtocolConfig& config);

// {"runs": [...], "summary": {...}} with the protocol settings under summary.protocol.
Json resultsJson(const std::vector<RunResult>& runs, const ProtocolConfig& config);

// A sequence of the comparison: the clip's own recording through `front`,
// packed one row per video frame (synth::packPerVideoFrame), its AAM
// parameters (NaN where not usable, and those frames not scored) and tracked
// landmarks aligned (similarity, per frame) to the AAM's mean shape, where
// the landmarks of predicted parameters are.
eval::EvalSequence evalSequenceOf(const train::TrainingClip& clip, const synth::FrontEndConfig& front,
                                  const aam::AamModel& aam);

}  // namespace mp::experiment

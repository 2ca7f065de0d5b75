#pragma once
// Training a model file (native: libtorch trains the encoder). From the
// training clips' audio (the speaker's own and text-to-speech voices) and AAM
// parameters:
//  1. the front end: the log-mel filterbank and the running CMVN's prior (the
//     speaker's own recordings at warp 1), and optionally the online VTLN
//     model;
//  2. the encoder, pre-trained as a regressor: a causal TCN on the normalised
//     filterbank -> a latentDim bottleneck -> (a linear read-out, dropped
//     afterwards) the standardised AAM parameters, every 10 ms against targets
//     interpolated from the 25 Hz video, each epoch on a fresh augmented copy
//     of every clip: a random VTLP warp, and with probability voiceFraction a
//     random TTS voice instead of the speaker's own recording; the clips held
//     out for validation choose the best epoch;
//  3. the SGPLVM with its latent points held at the encoder's output (the
//     back-constraint) at the video frames of the speaker's own recordings:
//     GPs to the video-rate audio features, to the AAM parameters, and GP
//     dynamics, fitted by SCG;
//  4. the articulation gain: the factor that makes the predicted mouth open
//     as far as the speaker's on the validation clips (predictions regress to
//     the mean);
//  5. when the clips carry viseme labels (train/viseme_labels.hpp), the
//     avatar channels (synth/avatar.hpp): their ranges and the visemes'
//     regression from the speaker's tracked faces.
#include <functional>
#include <string>
#include <vector>

#include "gp/sgplvm.hpp"
#include "synth/model.hpp"
#include "train/training_clips.hpp"

namespace mp::train {

struct TrainOptions {
    // Encoder.
    int channels = 128, blocks = 5, kernel = 3;
    // Frames (10 ms each) of look-ahead. 0: each 10 ms of look-ahead bought
    // about 0.004 mouth correlation on held-out voices (models/README.md) but
    // costs 10 ms of live latency, and only 0 keeps the face within 80 ms of a
    // live voice (95th percentile, bench_latency).
    int future = 0;
    double dropout = 0.1, weightDecay = 1e-4, learningRate = 2e-3;
    int epochs = 60, batchSize = 16;  // 60: validation loss 0.592 against 0.618 at 30 (models/README.md)
    std::vector<double> vtlpWarps = {0.80, 0.85, 0.90, 0.95, 1.0, 1.05, 1.10, 1.15, 1.20, 1.25};  // drawn uniformly
    double voiceFraction = 0.5;       // of the training copies spoken by a TTS voice (when there are voices)
    double validationFraction = 0.1;  // of the clips, held out of the encoder's training
    bool vtln = false;                // add the online VTLN model to the front end
    // SGPLVM (its latent dimension is the encoder's bottleneck; the latent is held fixed).
    gp::SgplvmConfig sgplvm;
    int hmmStates = 300;  // training latent points kept as Viterbi states (SGPLVM B)
    int minSegment = 10;  // shorter runs of usable frames are left out of the GPs
    uint64_t seed = 1;
    int threads = 2;      // libtorch's
    // Fits the SGPLVM of stage 3: gp::trainSgplvm when unset, or e.g. across
    // MPI ranks (train/ranked_sgplvm.hpp).
    using SgplvmFit = std::function<gp::SgplvmModel(const std::vector<Eigen::MatrixXf>& audio,
                                                    const std::vector<Eigen::MatrixXf>& visual,
                                                    const gp::SgplvmConfig& config, const gp::Mat& X0,
                                                    const gp::IterationCallback& callback)>;
    SgplvmFit fitSgplvm;

    void validate() const;  // throws std::invalid_argument naming the field
};

// Progress of the stages: a line per stage and a report per epoch/iteration.
struct TrainProgress {
    std::function<void(const std::string&)> stage;
    std::function<void(int epoch, int epochs, double trainLoss, double validationLoss, double eta)> epoch;
    gp::IterationCallback sgplvmIteration;
};

// The front end a model trained on `clips` has without VTLN: the filterbank
// and the running CMVN's prior from the speaker's own recordings (warp 1).
synth::FrontEndConfig frontEndOf(const std::vector<TrainingClip>& clips);

// The AAM goes into the model; `clips` as loadTrainingClips makes them (the
// same voices in every clip). Throws std::invalid_argument for bad options or
// unusable material.
synth::Model trainModel(const std::vector<TrainingClip>& clips, const aam::AamModel& aam, const TrainOptions& options,
                        const TrainProgress& progress = {});

}  // namespace mp::train

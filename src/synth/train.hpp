#pragma once
// Training a model file from a corpus: raw MFCC and AAM parameters of the
// chosen clips -> running-CMVN-normalised audio sequences (exactly as live
// synthesis will normalise them) and visual sequences cut at frames with no
// usable face -> SGPLVM -> a Model holding everything inference needs.
#include <string>
#include <vector>

#include "gp/sgplvm.hpp"
#include "io/corpus.hpp"
#include "synth/model.hpp"

namespace mp::synth {

struct TrainOptions {
    gp::SgplvmConfig sgplvm;
    int hmmStates = 300;    // training latent points kept as Viterbi states (SGPLVM B)
    int minSegment = 10;    // shorter runs of usable frames are left out
};

// The audio and visual training sequences of some clips, as the SGPLVM sees them.
struct TrainingSequences {
    std::vector<Eigen::MatrixXf> audio, visual;  // normalised MFCC, AAM parameters
    std::vector<std::string> clipOfSequence;
    int frames = 0, droppedFrames = 0;
};

// Global statistics of the raw MFCC of `clipIds`: the normaliser's prior.
audio::RunningCmvnParams cmvnPrior(const io::Corpus& corpus, const std::vector<std::string>& clipIds);

// Throws std::invalid_argument naming a clip that is missing or lacks MFCC or AAM arrays.
TrainingSequences trainingSequences(const io::Corpus& corpus, const std::vector<std::string>& clipIds,
                                    const audio::RunningCmvnParams& cmvn, int minSegment);

// The SGPLVM trained on sequences already normalised and cut (as
// trainingSequences makes them), in a Model with the AAM; the caller sets the
// audio front end (mfcc, cmvn). Throws std::invalid_argument when the visual
// width is not the AAM's parameter count.
Model modelFromSequences(const std::vector<Eigen::MatrixXf>& audio, const std::vector<Eigen::MatrixXf>& visual,
                         const aam::AamModel& aam, const TrainOptions& options,
                         const gp::IterationCallback& callback = {});

Model trainModel(const io::Corpus& corpus, const std::vector<std::string>& clipIds, const aam::AamModel& aam,
                 const TrainOptions& options, const gp::IterationCallback& callback = {});

}  // namespace mp::synth

#pragma once
// The evaluation protocol: train a method on training sequences, predict the
// visual features of each test sequence from its audio alone, and score the
// predictions against the ground truth (metrics.hpp):
//   rms_aam    RMS error of the visual (AAM) parameters, pooled over all
//              usable test frames and all dimensions;
//   rms_delta  the same on first differences, over pairs of consecutive
//              usable frames (smoothness / motion error);
//   lmd_px     mean distance of the 20 mouth landmarks, in pixels, between
//              landmarks reconstructed from the predicted parameters and the
//              tracked landmarks, pooled over usable test frames;
//   mouth_corr Pearson correlation of the predicted and tracked mouth
//              opening over the usable frames of a sequence, averaged over
//              the test sequences where it is defined (NaN if none is: e.g.
//              a prediction that never moves).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "eval/audio_to_visual.hpp"

namespace mp::eval {

struct EvalSequence {
    Eigen::MatrixXd audio;        // [T, A]
    Eigen::MatrixXd visual;       // [T, V] ground-truth visual parameters
    Eigen::MatrixXd landmarks;    // [T, 136] tracked landmarks (pixels); empty: no landmark scores
    std::vector<uint8_t> usable;  // [T], 1 = frame is scored; empty: every frame
};

// AAM parameters of one frame -> its 68 landmarks [136] (x0, y0, ..., x67, y67).
using LandmarkReconstruction = std::function<Eigen::VectorXf(const Eigen::VectorXf& aamParams)>;

struct MethodScores {
    std::string method;
    double rmsAam = 0, rmsDelta = 0, lmdPx = 0, mouthCorr = 0;  // NaN where not computable
    std::vector<Eigen::MatrixXd> predicted;                      // per test sequence, [T, V]
};

// Trains `method` on the training sequences (all frames, usable or not:
// the caller decides what to train on) and scores it on the test sequences.
// Landmark scores are NaN when `reconstruct` is empty or a test sequence has
// no landmarks.
MethodScores evaluateMethod(AudioToVisual& method, const std::vector<EvalSequence>& train,
                            const std::vector<EvalSequence>& test, const LandmarkReconstruction& reconstruct);

// The scoring half of evaluateMethod, for a method already trained (e.g. one
// model scored with several prediction settings).
MethodScores scoreMethod(const AudioToVisual& method, const std::vector<EvalSequence>& test,
                         const LandmarkReconstruction& reconstruct);

// Every method of the comparison with its settings chosen on validation data:
// mean face, energy regression, ridge regression, nearest neighbour, Voice Puppetry.
std::vector<std::unique_ptr<AudioToVisual>> standardMethods(uint64_t seed = 1);

struct TrainTestSplit {
    std::vector<size_t> train, test;  // disjoint sequence indices
};

// The paper's repeated random subsampling: `runs` independent draws of
// trainCount training and testCount test sequences out of n, disjoint within
// a run. Deterministic for a seed.
std::vector<TrainTestSplit> repeatedRandomSplits(size_t n, int runs, size_t trainCount, size_t testCount,
                                                 uint64_t seed);

}  // namespace mp::eval

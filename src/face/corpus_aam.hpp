#pragma once
// The AAM over a whole corpus (native: decodes each clip's source video):
// training from chosen clips, parameters for every frame of a clip, and the
// held-out evaluation figures.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "aam/fit.hpp"
#include "aam/trainer.hpp"
#include "io/corpus.hpp"

namespace mp::media {
struct RgbFrame;
}

namespace mp::face {

// A decoded video frame as an image.
aam::Image frameImage(const media::RgbFrame& frame);

// Every frame of a video; throws std::runtime_error naming the video if it cannot be read.
std::vector<aam::Image> readVideoFrames(const std::string& path);

struct CorpusTrainOptions {
    aam::TrainingOptions aam;
    int textureFrames = 3000;   // frames whose texture enters the texture and combined PCA
    // Frames (one per clip, spread over the clips) the background is chosen
    // from: the one nearest their per-pixel median.
    int backgroundFrames = 100;
};

// Trains on the frames of `clipIds` whose landmarks come from a real detection
// (interpolated ones are left out). Uses all cores; reports progress on stderr.
// Throws std::invalid_argument for an unknown clip id or no usable frame.
aam::AamModel trainFromCorpus(const io::Corpus& corpus, const std::vector<std::string>& clipIds,
                         const CorpusTrainOptions& options);

enum class ParamSource { Projection, Fit };
ParamSource parseParamSource(const std::string& name);  // "project" or "fit"

// AAM parameters of every frame of a clip ([T, P], NaN rows where the clip has no
// usable landmarks); `fitter` is needed for ParamSource::Fit.
Eigen::MatrixXf clipParams(const aam::AamModel& model, const io::CorpusClip& clip,
                           const std::vector<aam::Image>& frames, ParamSource source, const aam::AamFitter* fitter);

// Frames whose parameters lie beyond maxSd standard deviations of the AAM's
// training parameters in any mode did not show a face the model can explain
// (e.g. half-decoded MPEG frames with landmarks borrowed from a neighbour):
// they are marked unusable (landmarks and parameters NaN). Returns how many.
int flagImplausibleFrames(const aam::AamModel& model, io::CorpusClip& clip, float maxSd);

// Subtracts from every usable frame's parameters the clip's mean over its
// usable frames, so that a clip varies about the AAM's mean face. On GRID most
// parameter variance is per recording session (lighting, head position), which
// no audio can predict; centring leaves the speech, blinks and head motion
// within the clip, as per-utterance CMN does for the MFCCs. No-op for a clip
// without usable frames.
void centreOnClipMean(io::CorpusClip& clip);

// One way of getting parameters, judged on held-out frames against dlib and the video.
struct TrackingFigures {
    long frames = 0;
    double landmarkRmse = 0;   // px, reconstructed landmarks vs dlib's, RMS over points and frames
    double meanPsnr = 0;       // dB, face region of the reconstruction vs the real frame, mean over frames
    double worstPsnr = 0;      // dB, lowest frame
    double jitter = 0;         // px, RMS second difference of landmarks over consecutive frames
    double textureResidual = 0;  // median over frames of the mean squared normalised texture residual
                                 // (a median: a frame where dlib failed can have a residual 1e5 times the rest)
    // The mouth region (the outer lips' box grown by half a mouth width) at the
    // size the demo draws the face (kDisplayScale times the video's), mean over frames.
    double mouthPsnr = 0, mouthSsim = 0;
};

// The demo draws the 360x288 GRID frame about 720 pixels wide.
constexpr int kDisplayScale = 2;

struct EvalFigures {
    TrackingFigures projection, fit;
    double dlibJitter = 0;  // the same jitter measure on dlib's own landmarks
    bool withFit = false;
};

EvalFigures evaluateOnCorpus(const aam::AamModel& model, const io::Corpus& corpus,
                             const std::vector<std::string>& clipIds, bool withFit);

}  // namespace mp::face

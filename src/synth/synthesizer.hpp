#pragma once
// Audio -> latent points -> AAM parameters -> landmarks (Deena & Galata, sec. 4.1):
// offline over a whole recording with either initialisation of the paper, and
// streaming for live audio with a bounded look-ahead.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "synth/front_end.hpp"
#include "synth/model.hpp"
#include "synth/row_buffer.hpp"

namespace mp::synth {

// SGPLVM A: latent points from the back-constraint; SGPLVM B: Viterbi over
// training latent points. Both are then refined under eq. 9.
enum class LatentInit { BackConstraint, Hmm };
LatentInit parseLatentInit(const std::string& name);  // "bc" or "hmm"; throws std::invalid_argument

// Bounds on the integer options (the CLI and the JS API hold them too):
// 250 frames of look-ahead is 10 s of latency; 1000 refinement iterations is
// far past where refinement stops improving.
constexpr int kMaxLookahead = 250;
constexpr int kMaxRefineIterations = 1000;

struct SynthOptions {
    LatentInit init = LatentInit::BackConstraint;
    int refineIterations = 20;  // SCG iterations on eq. 9; 0 keeps the initialisation
};

struct SynthResult {
    static constexpr double kFps = 25.0;
    Eigen::MatrixXf latent;     // T x q
    Eigen::MatrixXf params;     // T x P, AAM parameters
    Eigen::MatrixXf landmarks;  // T x 2L, x0,y0,... in the model's video-frame pixels
    Eigen::VectorXf variance;   // T, GP predictive variance of the parameters
    int frames() const { return static_cast<int>(params.rows()); }
};

// Latent point -> AAM parameters, predictive variance and landmarks, without
// allocating (scratch is sized once per model).
class LatentDecoder {
public:
    explicit LatentDecoder(const Model& model);
    // Writes paramCount() and 2 * landmarkCount() floats; returns the variance.
    float decode(const gp::ConstRowRef& x, float* params, float* landmarks);

private:
    const Model& model_;
    Eigen::RowVectorXd z_;
    Eigen::VectorXf zf_;
};

// Offline synthesis of a mono recording at any rate in 8-96 kHz. Throws
// std::invalid_argument for audio shorter than one frame or bad samples.
SynthResult synthesize(const Model& model, const float* pcm, size_t n, double sampleRate,
                       const SynthOptions& options = {});
// The same from normalised features (frames x MFCC dim), e.g. from a corpus.
SynthResult synthesizeFeatures(const Model& model, const Eigen::MatrixXf& features, const SynthOptions& options = {});

// One synthesised frame; the pointers are valid during the callback only.
struct StreamFrame {
    int index = 0;         // 25 Hz frame number from the start of the stream
    double time = 0;       // start of the frame's audio, seconds
    const float* params = nullptr;
    const float* landmarks = nullptr;
    float variance = 0;
};
using FrameCallback = std::function<void(const StreamFrame&)>;

// Live synthesis: PCM arrives in chunks of any size; frame t is emitted once
// the audio of frames up to t + future + lookahead has arrived (future: the
// back-constraint's own audio context). lookahead 0 uses the back-constraint
// alone; lookahead K > 0 refines a window of K + 1 frames under eq. 9, anchored
// on the previous output, before emitting its first frame. At finish() the
// pending tail is refined jointly, so a look-ahead covering the whole
// utterance gives exactly offline synthesis A. Steady state allocates nothing.
class StreamingSynthesizer {
public:
    StreamingSynthesizer(const Model& model, double sampleRate, int lookahead, int refineIterations = 20);
    ~StreamingSynthesizer();

    void push(const float* pcm, size_t n, const FrameCallback& onFrame);
    void finish(const FrameCallback& onFrame);  // the stream ends; emits the rest

    int lookahead() const { return lookahead_; }
    // Frames of audio after frame t's own that frame t waits for.
    int latencyFrames() const;
    int framesEmitted() const { return emitted_; }

private:
    void encodeReady();
    void emitReady(const FrameCallback& onFrame);
    void emitWindow(int count, int windowFrames, const FrameCallback& onFrame);
    void appendFresh();
    void discardOld();

    const Model& model_;
    int lookahead_, iterations_;
    AudioFrontEnd frontEnd_;
    LatentDecoder decoder_;
    std::vector<float> fresh_;   // new normalised frames of one push
    RowBuffer feats_;            // normalised audio frames still needed
    RowBuffer latent_;           // latent points of frames [emitted_, encoded_)
    int received_ = 0, encoded_ = 0, emitted_ = 0;
    bool ended_ = false;
    Eigen::RowVectorXd prev_, window_;
    bool havePrev_ = false;
    std::unique_ptr<gp::LatentRefiner> refiner_;  // for full windows of lookahead + 1 frames
    gp::Mat winX_, winY_;
    std::vector<float> params_, landmarks_;
};

}  // namespace mp::synth

#pragma once
// Audio -> latent points -> AAM parameters -> landmarks (Deena & Galata, sec. 4.1).
// The encoder (the back-constraint) maps every 10 ms front-end frame to a
// latent point, decoded by the visual GP: offline over a whole recording, or
// streaming for live audio, frame n coming out once the encoder's future
// context has arrived. The paper's refinement under eq. 9 (SGPLVM A) and its
// Viterbi initialisation (SGPLVM B) work at the video rate of the training
// targets (25 Hz), on video-rate audio features.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "nn/streaming.hpp"
#include "synth/avatar.hpp"
#include "synth/frame_rates.hpp"
#include "synth/front_end.hpp"
#include "synth/model.hpp"

namespace mp::synth {

// SGPLVM A: latent points from the back-constraint; SGPLVM B: Viterbi over
// training latent points. Either is then refined under eq. 9 when asked.
enum class LatentInit { BackConstraint, Hmm };
LatentInit parseLatentInit(const std::string& name);  // "bc" or "hmm"; throws std::invalid_argument

// The bound on refinement iterations (the CLI and the JS API hold it too):
// 1000 is far past where refinement stops improving.
constexpr int kMaxRefineIterations = 1000;

struct SynthOptions {
    LatentInit init = LatentInit::BackConstraint;
    // SCG iterations on eq. 9. 0 keeps the initialisation: with the back-
    // constraint that is the encoder at its own rate, the most accurate on the
    // held-out clips (models/README.md); anything else runs at 25 Hz.
    int refineIterations = 0;
};

struct SynthResult {
    double fps = 0;             // frames per second of the rows below
    Eigen::MatrixXf latent;     // T x q
    Eigen::MatrixXf params;     // T x P, AAM parameters
    Eigen::MatrixXf landmarks;  // T x 2L, x0,y0,... in the model's video-frame pixels
    Eigen::VectorXf variance;   // T, GP predictive variance of the parameters
    std::vector<AvatarFrame> avatar;  // T avatar channels (none if the model has no avatar calibration)
    int frames() const { return static_cast<int>(params.rows()); }
};

// Latent point -> AAM parameters (articulation gain applied), predictive
// variance, the drawn face's landmarks and the avatar channels (of the
// model's own speaker's shape), without allocating (scratch is sized once per
// model).
class LatentDecoder {
public:
    explicit LatentDecoder(const Model& model);
    // Writes paramCount() and 2 * landmarkCount() floats, and `avatar` if the
    // model has avatar channels; returns the variance.
    float decode(const gp::ConstRowRef& x, float* params, float* landmarks, AvatarFrame& avatar);

private:
    const Model& model_;
    Eigen::RowVectorXd z_;
    std::vector<float> speaker_;  // the speaker's landmarks when another face is drawn
};

// Offline synthesis of a mono recording at any rate in 8-96 kHz. Throws
// std::invalid_argument for audio shorter than one frame or bad samples.
SynthResult synthesize(const Model& model, const float* pcm, size_t n, double sampleRate,
                       const SynthOptions& options = {});
// The same from normalised front-end frames (frames x front.dim()).
SynthResult synthesizeFeatures(const Model& model, const Eigen::MatrixXf& features, const SynthOptions& options = {});

// One synthesised frame; the pointers are valid during the callback only.
struct StreamFrame {
    int index = 0;         // frame number from the start of the stream (model.fps() per second)
    double time = 0;       // start of the frame's audio, seconds
    const float* params = nullptr;
    const float* landmarks = nullptr;
    float variance = 0;
    const AvatarFrame* avatar = nullptr;  // null if the model has no avatar calibration
};
using FrameCallback = std::function<void(const StreamFrame&)>;

// Live synthesis: PCM arrives in chunks of any size; frame n is emitted once
// the audio of frames up to n + the encoder's future context has arrived.
// Steady state allocates nothing.
class StreamingSynthesizer {
public:
    StreamingSynthesizer(const Model& model, double sampleRate);
    ~StreamingSynthesizer();

    void push(const float* pcm, size_t n, const FrameCallback& onFrame);
    void finish(const FrameCallback& onFrame);  // the stream ends; emits the rest

    // Audio after the start of frame n's that frame n waits for: the encoder's
    // future frames and one analysis window (the resampler's few ms aside).
    double latencySeconds() const;
    int framesEmitted() const { return emitted_; }
    double warp() const { return frontEnd_.warp(); }  // the VTLN warp in force

private:
    void encodeFresh(const FrameCallback& onFrame, bool ending);
    void emit(const FrameCallback& onFrame);

    const Model& model_;
    FrontEnd frontEnd_;
    nn::StreamingNetwork encoder_;
    LatentDecoder decoder_;
    std::vector<float> fresh_;  // new normalised frames of one push
    Eigen::RowVectorXf latentF_;
    Eigen::RowVectorXd latent_;
    int emitted_ = 0;
    bool ended_ = false;
    std::vector<float> params_, landmarks_;
    AvatarFrame avatar_;
};

}  // namespace mp::synth

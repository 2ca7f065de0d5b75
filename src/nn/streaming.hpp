#pragma once
// The forward of an nn::Network one frame at a time, for live audio: each
// conv keeps a ring of the last (kernel - 1) * dilation + 1 frames of its
// input, so a pushed frame costs one matrix-vector product per conv
// (Network::multiplyAdds()). Nothing is allocated after construction.
//
// Output frame n comes out once input frame n + future has been pushed;
// flush() ends the stream, repeating the last frame as Network::forward does.
// The outputs equal Network::forward's to rounding (within about 1e-6
// relative), not bit for bit: forward computes all frames of a conv with
// matrix-matrix products (one per tap) and this with one matrix-vector
// product per frame, and the two sum the same terms in different orders.
#include <vector>

#include "nn/network.hpp"

namespace mp::nn {

class StreamingNetwork {
public:
    // Keeps a reference: `net` must outlive the stream and not change.
    explicit StreamingNetwork(const Network& net);

    // Takes inputs() floats. When an output frame is due, writes its
    // outputs() floats to `out` and returns true.
    bool push(const float* in, float* out);
    // The stream ends: writes the next pending output frame and returns true,
    // or returns false when none is left (call until false).
    bool flush(float* out);
    // Back to an empty stream (zero history).
    void reset();

    int latencyFrames() const { return net_.future(); }  // frames pushed after n before n comes out
    long pushed() const { return pushed_; }
    long emitted() const { return emitted_; }

private:
    struct ConvState {
        Frames ring;           // (kernel - 1) * dilation + 1 rows of the conv's input
        Eigen::VectorXf taps;  // kernel * in, gathered oldest first
        Eigen::VectorXf out;
    };
    const Eigen::VectorXf& run(const float* in);

    const Network& net_;
    std::vector<ConvState> convs_;
    std::vector<Eigen::VectorXf> saved_;
    Eigen::VectorXf input_, last_;
    long pushed_ = 0, emitted_ = 0, ends_ = 0;  // ends_: frames of flush() padding pushed
};

}  // namespace mp::nn

#include "eval/frame_rate_adapters.hpp"

#include <stdexcept>

namespace mp::eval {

namespace {

void requireSameLengths(const std::string& method, const std::vector<Eigen::MatrixXd>& audio,
                        const std::vector<Eigen::MatrixXd>& visual) {
    if (audio.empty() || audio.size() != visual.size())
        throw std::invalid_argument(method + " train: needs as many (> 0) audio as visual sequences");
    for (size_t i = 0; i < audio.size(); ++i)
        if (audio[i].rows() != visual[i].rows())
            throw std::invalid_argument(method + " train: sequence " + std::to_string(i) + " has " +
                                        std::to_string(audio[i].rows()) + " audio but " +
                                        std::to_string(visual[i].rows()) + " visual frames");
}

}  // namespace

VideoRateMethod::VideoRateMethod(std::unique_ptr<AudioToVisual> inner, synth::FrameRates rates, int minSegment)
    : inner_(std::move(inner)), rates_(rates), minSegment_(minSegment) {
    rates_.validate();
    if (minSegment_ < 1) throw std::invalid_argument("VideoRateMethod: minSegment must be >= 1");
}

Eigen::MatrixXd VideoRateMethod::videoRate(const Eigen::MatrixXd& packed) const {
    const Eigen::MatrixXf frames = synth::unpackPerVideoFrame(packed.cast<float>(), rates_);
    return synth::videoRateFeatures(frames, rates_).cast<double>();
}

void VideoRateMethod::train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) {
    requireSameLengths(name(), audio, visual);
    std::vector<Eigen::MatrixXd> a, v;
    for (size_t i = 0; i < audio.size(); ++i) {
        const Eigen::MatrixXd y = videoRate(audio[i]);
        for (Eigen::Index t = 0; t < visual[i].rows();) {
            Eigen::Index end = t;
            while (end < visual[i].rows() && visual[i].row(end).allFinite()) ++end;
            if (end - t >= minSegment_) {
                a.push_back(y.middleRows(t, end - t));
                v.push_back(visual[i].middleRows(t, end - t));
            }
            t = end + 1;
        }
    }
    if (a.empty())
        throw std::invalid_argument(name() + " train: no run of " + std::to_string(minSegment_) +
                                    " frames with finite visual parameters");
    inner_->train(a, v);
}

Eigen::MatrixXd VideoRateMethod::predict(const Eigen::MatrixXd& audio) const { return inner_->predict(videoRate(audio)); }

EncoderRateMethod::EncoderRateMethod(std::unique_ptr<AudioToVisual> inner, synth::FrameRates rates)
    : inner_(std::move(inner)), rates_(rates) {
    rates_.validate();
}

void EncoderRateMethod::train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) {
    requireSameLengths(name(), audio, visual);
    std::vector<Eigen::MatrixXd> a;
    for (const auto& packed : audio) a.push_back(synth::unpackPerVideoFrame(packed.cast<float>(), rates_).cast<double>());
    inner_->train(a, visual);
}

Eigen::MatrixXd EncoderRateMethod::predict(const Eigen::MatrixXd& audio) const {
    return inner_->predict(synth::unpackPerVideoFrame(audio.cast<float>(), rates_).cast<double>());
}

}  // namespace mp::eval

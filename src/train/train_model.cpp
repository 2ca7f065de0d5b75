#include "train/train_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "audio/mfcc.hpp"
#include "common/random.hpp"
#include "eval/metrics.hpp"
#include "learn/encoder.hpp"
#include "learn/trainer.hpp"
#include "synth/frame_rates.hpp"
#include "synth/synthesizer.hpp"

namespace mp::train {

namespace {

void require(bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("train: " + what);
}

// The running CMVN of the front end, its prior from the speaker's own
// filterbank frames (warp 1) of every training clip.
audio::RunningCmvnParams cmvnPriorOf(const std::vector<Eigen::MatrixXf>& own) {
    Eigen::Index rows = 0;
    for (const auto& m : own) rows += m.rows();
    require(rows > 0, "no audio frames in the training clips");
    Eigen::MatrixXf all(rows, own.front().cols());
    rows = 0;
    for (const auto& m : own) {
        all.middleRows(rows, m.rows()) = m;
        rows += m.rows();
    }
    audio::RunningCmvnParams cmvn;
    cmvn.prior = audio::CmvnStats::of(all);
    cmvn.priorFrames = 200;         // 2 s at 10 ms
    cmvn.timeConstantFrames = 400;  // 4 s
    return cmvn;
}

// Every clip's tracks as normalised front-end frames: [clip][track][warp].
using Features = std::vector<std::vector<std::vector<nn::Frames>>>;

Features normalisedFeatures(const std::vector<TrainingClip>& clips, const std::vector<double>& warps,
                            const audio::RunningCmvnParams& cmvn,
                            const std::vector<std::vector<std::vector<Eigen::MatrixXf>>>& raw) {
    Features f(clips.size());
    for (size_t c = 0; c < clips.size(); ++c) {
        f[c].resize(raw[c].size());
        for (size_t s = 0; s < raw[c].size(); ++s)
            for (size_t w = 0; w < warps.size(); ++w) f[c][s].push_back(synth::normalizeRaw(raw[c][s][w], cmvn));
    }
    return f;
}

// The encoder with its read-out (the last layer) removed: its output is the latent point.
nn::Network withoutReadout(const nn::Network& net) {
    nn::Spec spec = net.spec();
    spec.layers.pop_back();
    nn::Network out(spec);
    for (int i = 0; i < out.convCount(); ++i) out.conv(i) = net.conv(i);
    return out;
}

// Per-frame targets of a track of `frames` front-end frames: the standardised
// AAM parameters interpolated at each frame's centre; unscored frames are 0.
learn::Sample sampleOf(const nn::Frames& inputs, const TrainingClip& clip, const synth::FrameRates& rates,
                       const Eigen::RowVectorXd& mean, const Eigen::RowVectorXd& scale) {
    learn::Sample s;
    s.inputs = inputs;
    const Eigen::MatrixXd z = synth::visualAtEncoderFrames(clip.aam.cast<double>(), inputs.rows(), rates);
    s.targets.resize(z.rows(), z.cols());
    s.mask.resize(size_t(z.rows()));
    for (Eigen::Index n = 0; n < z.rows(); ++n) {
        const bool ok = z.row(n).allFinite();
        s.mask[size_t(n)] = ok;
        if (ok)
            s.targets.row(n) = ((z.row(n) - mean).array() / scale.array()).matrix().cast<float>();
        else
            s.targets.row(n).setZero();
    }
    return s;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? std::numeric_limits<double>::quiet_NaN() : v[v.size() / 2];
}

}  // namespace

synth::FrontEndConfig frontEndOf(const std::vector<TrainingClip>& clips) {
    synth::FrontEndConfig front;
    front.fbank = audio::MfccConfig::fbank();
    std::vector<Eigen::MatrixXf> own;
    for (const auto& c : clips) {
        require(!c.audio.empty(), "clip '" + c.id + "' has no audio");
        const AudioTrack& t = c.audio.front();
        own.push_back(audio::computeMfcc(t.samples.data(), t.samples.size(), t.sampleRate, front.fbank));
    }
    front.cmvn = cmvnPriorOf(own);
    return front;
}

void TrainOptions::validate() const {
    require(channels >= 1 && blocks >= 1 && kernel >= 1, "channels, blocks and kernel must be >= 1");
    require(future >= 0 && future <= 8, "future must be in [0, 8] frames (0-80 ms)");
    require(dropout >= 0 && dropout < 1, "dropout must be in [0, 1)");
    require(weightDecay >= 0 && learningRate > 0, "weight decay must be >= 0 and the learning rate > 0");
    require(epochs >= 1 && batchSize >= 1, "epochs and batch size must be >= 1");
    require(!vtlpWarps.empty(), "at least one VTLP warp (1.0: none)");
    for (double w : vtlpWarps) audio::MfccConfig::fbank().validateWarp(w);
    require(voiceFraction >= 0 && voiceFraction <= 1, "voiceFraction must be in [0, 1]");
    require(validationFraction > 0 && validationFraction < 1, "validationFraction must be in (0, 1)");
    require(hmmStates >= 1 && minSegment >= 1, "hmmStates and minSegment must be >= 1");
    require(threads >= 1, "threads must be >= 1");
    sgplvm.validate();
}

synth::Model trainModel(const std::vector<TrainingClip>& clips, const aam::AamModel& aam, const TrainOptions& options,
                        const TrainProgress& progress) {
    options.validate();
    require(clips.size() >= 2, "at least two training clips are needed (one is held out for validation)");
    const size_t tracks = clips.front().audio.size();
    for (const auto& c : clips) {
        require(c.audio.size() == tracks, "clip '" + c.id + "' has another number of voices");
        require(c.aam.cols() == aam.paramCount(), "clip '" + c.id + "': the corpus AAM parameters (" +
                                                      std::to_string(c.aam.cols()) + ") do not match the AAM (" +
                                                      std::to_string(aam.paramCount()) + ")");
    }
    auto say = [&](const std::string& s) {
        if (progress.stage) progress.stage(s);
    };
    Rng rng(options.seed);

    // 1. Front end: filterbank frames of every track at every VTLP warp; the prior from the speaker's own at warp 1.
    synth::FrontEndConfig front;
    front.fbank = audio::MfccConfig::fbank();
    const std::vector<double>& warps = options.vtlpWarps;
    const auto unit = std::find(warps.begin(), warps.end(), 1.0);
    require(unit != warps.end(), "the VTLP warps must include 1.0");
    const size_t unitWarp = size_t(unit - warps.begin());
    say("filterbank of " + std::to_string(clips.size()) + " clips x " + std::to_string(tracks) + " tracks x " +
        std::to_string(warps.size()) + " warps");
    std::vector<std::vector<std::vector<Eigen::MatrixXf>>> raw(clips.size());
    for (size_t c = 0; c < clips.size(); ++c)
        for (const AudioTrack& t : clips[c].audio)
            raw[c].push_back(audio::computeMfccAtWarps(t.samples.data(), t.samples.size(), t.sampleRate, front.fbank, warps));
    std::vector<Eigen::MatrixXf> own;
    for (const auto& r : raw) own.push_back(r[0][unitWarp]);
    front.cmvn = cmvnPriorOf(own);
    if (options.vtln) {
        say("online VTLN model");
        audio::VtlnTraining vt;
        vt.cmvnPriorFrames = front.cmvn.priorFrames;
        vt.cmvnTimeConstantFrames = front.cmvn.timeConstantFrames;
        vt.gmm.seed = options.seed;
        front.vtln = audio::trainVtln(own, vt);
    }
    const Features feats = normalisedFeatures(clips, warps, front.cmvn, raw);
    raw.clear();

    // 2. The encoder, pre-trained as a regressor through a bottleneck.
    const synth::FrameRates rates = synth::FrameRates::of(front.fbank, synth::Model::kVideoFps);
    std::vector<size_t> order(clips.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    rng.shuffle(order);
    const size_t nVal = std::max<size_t>(1, size_t(std::lround(options.validationFraction * double(clips.size()))));
    const std::vector<size_t> valClips(order.begin(), order.begin() + long(nVal));
    const std::vector<size_t> trainClips(order.begin() + long(nVal), order.end());

    Eigen::RowVectorXd mean = Eigen::RowVectorXd::Zero(aam.paramCount()), scale(aam.paramCount());
    {
        Eigen::RowVectorXd sq = Eigen::RowVectorXd::Zero(aam.paramCount());
        double n = 0;
        for (size_t c : trainClips)
            for (Eigen::Index t = 0; t < clips[c].aam.rows(); ++t)
                if (clips[c].aam.row(t).allFinite()) {
                    const Eigen::RowVectorXd z = clips[c].aam.row(t).cast<double>();
                    mean += z;
                    sq += z.cwiseProduct(z);
                    n += 1;
                }
        require(n > 0, "no usable frames in the training clips");
        mean /= n;
        scale = (sq / n - mean.cwiseProduct(mean)).cwiseMax(1e-12).cwiseSqrt();
    }
    const int q = options.sgplvm.latentDim;
    nn::Spec spec = nn::tcnSpec(front.dim(), options.channels, options.blocks, q, options.kernel, options.future);
    spec.layers.push_back(nn::Layer::conv(q, aam.paramCount()));  // the read-out
    learn::EncoderOptions eo;
    eo.dropout = options.dropout;
    eo.weightDecay = options.weightDecay;
    eo.seed = options.seed;
    eo.threads = options.threads;
    learn::Encoder encoder(spec, eo);
    const bool voices = tracks > 1;
    const uint64_t sampleSeed = rng.next();
    const learn::Sampler sample = [&](int epoch, size_t i) {
        Rng r(sampleSeed ^ (uint64_t(epoch) * 0x9e3779b97f4a7c15ull) ^ (uint64_t(i) << 20));
        const size_t c = trainClips[i];
        const size_t track = voices && r.uniform() < options.voiceFraction ? 1 + r.below(tracks - 1) : 0;
        const size_t warp = r.below(warps.size());
        return sampleOf(feats[c][track][warp], clips[c], rates, mean, scale);
    };
    std::vector<learn::Sample> validation;
    for (size_t c : valClips) validation.push_back(sampleOf(feats[c][0][unitWarp], clips[c], rates, mean, scale));
    learn::TrainOptions to;
    to.epochs = options.epochs;
    to.batchSize = options.batchSize;
    to.learningRate = options.learningRate;
    to.seed = options.seed;
    say("encoder: " + std::to_string(spec.parameterCount()) + " weights, " + std::to_string(trainClips.size()) +
        " clips (" + std::to_string(valClips.size()) + " held out), " + std::to_string(options.epochs) + " epochs");
    const learn::TrainResult trained = learn::train(encoder, trainClips.size(), sample, to, validation, [&](const learn::EpochReport& e) {
        if (progress.epoch) progress.epoch(e.epoch, e.epochs, e.trainLoss, e.validationLoss, e.eta);
    });

    synth::Model model;
    model.front = front;
    model.encoder = withoutReadout(trained.network);
    model.aam = aam;
    model.gain = Eigen::VectorXf::Ones(aam.paramCount());

    // 3. The SGPLVM on the latent points the encoder gives the speaker's own recordings.
    std::vector<Eigen::MatrixXf> audioSeqs, visualSeqs;
    std::vector<Eigen::MatrixXd> latentSeqs;
    int frames = 0;
    for (size_t c = 0; c < clips.size(); ++c) {
        const nn::Frames& f = feats[c][0][unitWarp];
        const nn::Frames latent = model.encoder.forward(f);
        const Eigen::MatrixXf y = synth::videoRateFeatures(f, rates);
        const Eigen::Index T = std::min<Eigen::Index>(y.rows(), clips[c].aam.rows());
        for (Eigen::Index t = 0; t < T;) {
            Eigen::Index end = t;
            while (end < T && clips[c].aam.row(end).allFinite()) ++end;
            if (end - t >= options.minSegment) {
                const Eigen::Index len = end - t;
                Eigen::MatrixXd x(len, q);
                for (Eigen::Index k = 0; k < len; ++k) x.row(k) = latent.row(rates.encoderFrame(t + k)).cast<double>();
                audioSeqs.push_back(y.middleRows(t, len));
                visualSeqs.push_back(clips[c].aam.middleRows(t, len));
                latentSeqs.push_back(x);
                frames += int(len);
            }
            t = std::max(end, t + 1);
        }
    }
    require(!audioSeqs.empty(), "no usable training frames in the chosen clips");
    gp::Mat X0(frames, q);
    Eigen::Index row = 0;
    for (const auto& x : latentSeqs) {
        X0.middleRows(row, x.rows()) = x;
        row += x.rows();
    }
    gp::SgplvmConfig cfg = options.sgplvm;
    cfg.learnLatent = false;
    say("SGPLVM: " + std::to_string(frames) + " frames in " + std::to_string(audioSeqs.size()) + " sequences");
    const gp::SgplvmModel sg =
        options.fitSgplvm ? options.fitSgplvm(audioSeqs, visualSeqs, cfg, X0, progress.sgplvmIteration)
                          : gp::trainSgplvm(audioSeqs, visualSeqs, cfg, X0, nullptr, progress.sgplvmIteration);
    model.sgplvm = gp::SgplvmInference::fromModel(sg, options.hmmStates);

    // 4. Articulation: how far the predicted mouth opens on the held-out clips, against the speaker's.
    std::vector<double> ratios;
    for (size_t c : valClips) {
        const synth::SynthResult r = synth::synthesizeFeatures(model, feats[c][0][unitWarp]);
        std::vector<Eigen::Index> rows;
        for (Eigen::Index t = 0; t < clips[c].aam.rows() && rates.encoderFrame(t) < r.frames(); ++t)
            if (clips[c].aam.row(t).allFinite()) rows.push_back(t);
        if (rows.size() < 3) continue;
        Eigen::MatrixXd predicted(rows.size(), r.landmarks.cols()), truth(rows.size(), clips[c].landmarks.cols());
        for (size_t k = 0; k < rows.size(); ++k) {
            predicted.row(long(k)) = r.landmarks.row(rates.encoderFrame(rows[k])).cast<double>();
            truth.row(long(k)) = clips[c].landmarks.row(rows[k]).cast<double>();
        }
        const Eigen::VectorXd p = eval::mouthOpening(predicted), t = eval::mouthOpening(truth);
        const double sp = std::sqrt((p.array() - p.mean()).square().mean()), st = std::sqrt((t.array() - t.mean()).square().mean());
        if (sp > 0 && st > 0) ratios.push_back(sp / st);
    }
    const double ratio = median(ratios);
    if (std::isfinite(ratio) && ratio > 0) model.gain.setConstant(float(std::clamp(1.0 / ratio, 1.0, 3.0)));
    say("articulation gain " + std::to_string(model.gain[0]) + " (predicted/true mouth-opening spread " +
        std::to_string(ratio) + " on " + std::to_string(ratios.size()) + " held-out clips)");

    // 5. The avatar channels: their ranges and the visemes' regression from the speaker's tracked faces,
    //    when the clips have viseme labels.
    const bool labelled = std::any_of(clips.begin(), clips.end(), [](const TrainingClip& c) { return !c.visemes.empty(); });
    if (model.landmarkCount() == 68 && labelled) {
        std::vector<Eigen::MatrixXf> tracked;
        std::vector<std::vector<int>> visemes;
        for (const auto& c : clips) {
            tracked.push_back(c.landmarks);
            visemes.push_back(c.visemes.empty() ? std::vector<int>(size_t(c.landmarks.rows()), -1) : c.visemes);
        }
        say("avatar channels: ranges and visemes from the tracked faces");
        model.avatar = synth::AvatarCalibration::fromTracked(tracked, visemes);
    } else {
        say("no avatar channels: " + std::string(labelled ? "the AAM has no 68 landmarks" : "the clips have no viseme labels"));
    }

    std::string ids;
    for (const auto& c : clips) ids += (ids.empty() ? "" : ",") + c.id;
    model.info["training_clips"] = ids;
    model.info["training_frames"] = std::to_string(frames);
    model.info["encoder_best_epoch"] = std::to_string(trained.bestEpoch);
    model.info["final_objective"] = std::to_string(sg.optimisation.objective);
    return model;
}

}  // namespace mp::train

#include "face/corpus_aam.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "host/parallel.hpp"
#include "host/progress.hpp"
#include "media/video_reader.hpp"

namespace mp::face {

using aam::AamFitter;
using aam::AamModel;
using aam::FrameParams;
using aam::Image;
using aam::Shape;

Image frameImage(const media::RgbFrame& frame) {
    Image im;
    im.width = frame.width;
    im.height = frame.height;
    im.rgb = frame.rgb;
    return im;
}

std::vector<Image> readVideoFrames(const std::string& path) {
    media::VideoReader reader(path);
    std::vector<Image> frames;
    media::RgbFrame f;
    while (reader.next(f)) frames.push_back(frameImage(f));
    return frames;
}

namespace {

const io::CorpusClip& clipOf(const io::Corpus& corpus, const std::string& id) {
    const io::CorpusClip* c = corpus.find(id);
    if (!c) throw std::invalid_argument("clip '" + id + "' is not in the corpus");
    return *c;
}

Shape landmarksAt(const io::CorpusClip& clip, Eigen::Index t) { return clip.landmarks.row(t).transpose(); }

bool detectedAt(const io::CorpusClip& clip, Eigen::Index t) {
    return clip.detected[t] && clip.usable[t] && clip.landmarks.row(t).allFinite();
}

// The frames of a clip, checked against the landmark track it must match.
std::vector<Image> clipFrames(const io::CorpusClip& clip, int width, int height) {
    std::vector<Image> frames = readVideoFrames(clip.source);
    if (Eigen::Index(frames.size()) < clip.frames())
        throw std::runtime_error("clip '" + clip.id + "': video has " + std::to_string(frames.size()) +
                                 " frames, the corpus " + std::to_string(clip.frames()));
    if (!frames.empty()) aam::requireSize(frames[0], width, height, "clip '" + clip.id + "' video frame");
    return frames;
}

}  // namespace

AamModel trainFromCorpus(const io::Corpus& corpus, const std::vector<std::string>& clipIds,
                         const CorpusTrainOptions& options) {
    if (clipIds.empty()) throw std::invalid_argument("no training clips");
    std::vector<const io::CorpusClip*> clips;
    for (const auto& id : clipIds) clips.push_back(&clipOf(corpus, id));

    // Stage 1 needs landmarks only.
    std::vector<Shape> shapes;
    std::vector<std::pair<size_t, Eigen::Index>> where;  // (clip, frame) of each shape
    for (size_t c = 0; c < clips.size(); ++c)
        for (Eigen::Index t = 0; t < clips[c]->frames(); ++t)
            if (detectedAt(*clips[c], t)) {
                shapes.push_back(landmarksAt(*clips[c], t));
                where.emplace_back(c, t);
            }
    if (shapes.size() < 3) throw std::invalid_argument("the training clips have fewer than 3 detected frames");
    const aam::AamTrainer trainer(shapes, corpus.videoWidth, corpus.videoHeight, options.aam);

    // Stage 2: textures of every k-th detected frame, decoded clip by clip.
    const size_t stride = std::max<size_t>(1, shapes.size() / size_t(std::max(options.textureFrames, 3)));
    std::vector<std::vector<Eigen::Index>> picked(clips.size());
    std::vector<Shape> pickedShapes;
    for (size_t i = 0; i < shapes.size(); i += stride) picked[where[i].first].push_back(where[i].second);
    std::vector<size_t> firstRow(clips.size() + 1, 0);
    for (size_t c = 0; c < clips.size(); ++c) firstRow[c + 1] = firstRow[c] + picked[c].size();
    for (size_t c = 0; c < clips.size(); ++c)
        for (Eigen::Index t : picked[c]) pickedShapes.push_back(landmarksAt(*clips[c], t));

    const size_t bgStride = std::max<size_t>(1, clips.size() / size_t(std::max(options.backgroundFrames, 1)));
    Eigen::MatrixXf textures(firstRow.back(), trainer.warp().textureSize());
    std::vector<Image> backgrounds((clips.size() + bgStride - 1) / bgStride);
    Progress progress("aam train: textures", clips.size());
    parallelFor(clips.size(), [&](size_t c) {
        const std::vector<Image> frames = clipFrames(*clips[c], corpus.videoWidth, corpus.videoHeight);
        Eigen::VectorXf g(textures.cols());
        for (size_t k = 0; k < picked[c].size(); ++k) {
            trainer.warp().sample(frames[picked[c][k]], landmarksAt(*clips[c], picked[c][k]), g.data());
            textures.row(firstRow[c] + k) = g.transpose();  // rows are disjoint per clip
        }
        if (c % bgStride == 0) {
            // The detected frame nearest the middle, brought to the reference pose so that
            // the median keeps the head sharp although it sits differently in each clip.
            const Eigen::Index mid = clips[c]->frames() / 2;
            for (Eigen::Index d = 0; d <= mid; ++d)
                for (Eigen::Index t : {mid - d, mid + d})
                    if (t >= 0 && t < clips[c]->frames() && backgrounds[c / bgStride].empty() &&
                        detectedAt(*clips[c], t))
                        backgrounds[c / bgStride] = aam::warpBySimilarity(
                            frames[t], aam::alignSimilarity(trainer.meanShape(), landmarksAt(*clips[c], t)));
        }
        progress.advance();
    });
    progress.finish();
    backgrounds.erase(std::remove_if(backgrounds.begin(), backgrounds.end(), [](const Image& im) { return im.empty(); }),
                      backgrounds.end());
    return trainer.build(textures, pickedShapes, aam::medoidImage(backgrounds));
}

ParamSource parseParamSource(const std::string& name) {
    if (name == "project") return ParamSource::Projection;
    if (name == "fit") return ParamSource::Fit;
    throw std::invalid_argument("parameter source must be 'project' or 'fit', got '" + name + "'");
}

Eigen::MatrixXf clipParams(const AamModel& model, const io::CorpusClip& clip, const std::vector<Image>& frames,
                           ParamSource source, const AamFitter* fitter) {
    if (source == ParamSource::Fit && !fitter) throw std::invalid_argument("clipParams: fitting needs a fitter");
    Eigen::MatrixXf out = Eigen::MatrixXf::Constant(clip.frames(), model.paramCount(),
                                                    std::numeric_limits<float>::quiet_NaN());
    for (Eigen::Index t = 0; t < clip.frames() && t < Eigen::Index(frames.size()); ++t) {
        if (!clip.usable[t] || !clip.landmarks.row(t).allFinite()) continue;
        const Shape lm = landmarksAt(clip, t);
        out.row(t) = (source == ParamSource::Fit ? fitter->fit(frames[t], lm).frame.params
                                                 : model.project(lm, frames[t]).params)
                         .transpose();
    }
    return out;
}

int flagImplausibleFrames(const AamModel& model, io::CorpusClip& clip, float maxSd) {
    const Eigen::ArrayXf limit = maxSd * model.paramVariance().array().sqrt();
    int flagged = 0;
    for (Eigen::Index t = 0; t < clip.aam.rows(); ++t) {
        if (!clip.usable[size_t(t)] || (clip.aam.row(t).transpose().array().abs() <= limit).all()) continue;
        clip.usable[size_t(t)] = 0;
        clip.detected[size_t(t)] = 0;
        clip.landmarks.row(t).setConstant(std::numeric_limits<float>::quiet_NaN());
        clip.aam.row(t).setConstant(std::numeric_limits<float>::quiet_NaN());
        ++flagged;
    }
    return flagged;
}

void centreOnClipMean(io::CorpusClip& clip) {
    Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(clip.aam.cols());
    long count = 0;
    for (Eigen::Index t = 0; t < clip.aam.rows(); ++t)
        if (clip.usable[size_t(t)] && clip.aam.row(t).allFinite()) sum += clip.aam.row(t).cast<double>(), ++count;
    if (!count) return;
    const Eigen::RowVectorXf mean = (sum / double(count)).cast<float>();
    for (Eigen::Index t = 0; t < clip.aam.rows(); ++t)
        if (clip.usable[size_t(t)]) clip.aam.row(t) -= mean;
}

namespace {

// Sums from which one method's TrackingFigures are made.
struct Tally {
    long frames = 0, accelTerms = 0;
    double sqLandmark = 0, psnrSum = 0, worst = std::numeric_limits<double>::infinity(), sqAccel = 0;
    double mouthPsnrSum = 0, mouthSsimSum = 0;
    std::vector<double> residuals;

    void add(const Tally& o) {
        frames += o.frames, accelTerms += o.accelTerms;
        sqLandmark += o.sqLandmark, psnrSum += o.psnrSum, sqAccel += o.sqAccel;
        mouthPsnrSum += o.mouthPsnrSum, mouthSsimSum += o.mouthSsimSum;
        residuals.insert(residuals.end(), o.residuals.begin(), o.residuals.end());
        worst = std::min(worst, o.worst);
    }
    TrackingFigures figures(int points) {
        TrackingFigures f;
        f.frames = frames;
        if (!frames) return f;
        f.landmarkRmse = std::sqrt(sqLandmark / (double(frames) * points));
        f.meanPsnr = psnrSum / double(frames);
        f.mouthPsnr = mouthPsnrSum / double(frames);
        f.mouthSsim = mouthSsimSum / double(frames);
        f.worstPsnr = worst;
        f.jitter = accelTerms ? std::sqrt(sqAccel / double(accelTerms)) : 0;
        std::nth_element(residuals.begin(), residuals.begin() + residuals.size() / 2, residuals.end());
        f.textureResidual = residuals[residuals.size() / 2];
        return f;
    }
};

// Squared second differences of the landmark tracks over runs of three consecutive frames.
void addJitter(const std::vector<Shape>& track, const std::vector<bool>& valid, Tally& t) {
    for (size_t i = 2; i < track.size(); ++i) {
        if (!valid[i] || !valid[i - 1] || !valid[i - 2]) continue;
        t.sqAccel += (track[i] - 2 * track[i - 1] + track[i - 2]).squaredNorm();
        t.accelTerms += long(track[i].size() / 2);
    }
}

// The mouth region of a frame (the outer lips' box in `lips` grown by half a
// mouth width) at the demo's display size.
Image mouthAtDisplaySize(const Image& img, const Shape& lips) {
    float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
    for (int i = 48; i < 60; ++i) {
        x0 = std::min(x0, lips[2 * i]), x1 = std::max(x1, lips[2 * i]);
        y0 = std::min(y0, lips[2 * i + 1]), y1 = std::max(y1, lips[2 * i + 1]);
    }
    const float m = 0.5f * (x1 - x0);
    const int left = int(std::floor(x0 - m)), top = int(std::floor(y0 - m));
    const Image region = aam::crop(img, left, top, int(std::ceil(x1 + m)) - left, int(std::ceil(y1 + m)) - top);
    return aam::resized(region, kDisplayScale * region.width, kDisplayScale * region.height);
}

void scoreFrame(const AamModel& model, const AamFitter& fitter, const Image& frame, const Shape& dlib,
                FrameParams f, Tally& tally, Shape& reconstructed) {
    reconstructed = model.framedShape(f);
    tally.sqLandmark += (reconstructed - dlib).squaredNorm();
    Image drawn = frame;
    std::vector<uint8_t> coverage;
    model.renderOver(f, drawn, &coverage);
    const double p = aam::psnr(frame, drawn, coverage);
    tally.psnrSum += p;
    tally.worst = std::min(tally.worst, p);
    const Image realMouth = mouthAtDisplaySize(frame, dlib), drawnMouth = mouthAtDisplaySize(drawn, dlib);
    tally.mouthPsnrSum += aam::psnr(realMouth, drawnMouth);
    tally.mouthSsimSum += aam::ssim(realMouth, drawnMouth);
    tally.residuals.push_back(fitter.residual(frame, f));
    ++tally.frames;
}

}  // namespace

EvalFigures evaluateOnCorpus(const AamModel& model, const io::Corpus& corpus, const std::vector<std::string>& clipIds,
                             bool withFit) {
    if (clipIds.empty()) throw std::invalid_argument("no evaluation clips");
    if (corpus.videoWidth != model.frameWidth() || corpus.videoHeight != model.frameHeight())
        throw std::invalid_argument("the corpus video is " + std::to_string(corpus.videoWidth) + "x" +
                                    std::to_string(corpus.videoHeight) + ", the AAM was trained on " +
                                    std::to_string(model.frameWidth()) + "x" + std::to_string(model.frameHeight()));
    std::vector<const io::CorpusClip*> clips;
    for (const auto& id : clipIds) clips.push_back(&clipOf(corpus, id));
    const AamFitter fitter(model);
    Tally proj, fit, dlib;
    std::mutex mu;
    Progress progress("aam eval", clips.size());
    parallelFor(clips.size(), [&](size_t c) {
        const io::CorpusClip& clip = *clips[c];
        const std::vector<Image> frames = clipFrames(clip, corpus.videoWidth, corpus.videoHeight);
        Tally p, f, d;
        const size_t T = size_t(clip.frames());
        std::vector<Shape> dlibTrack(T), projTrack(T), fitTrack(T);
        std::vector<bool> valid(T, false);
        for (size_t t = 0; t < T; ++t) {
            if (!detectedAt(clip, Eigen::Index(t))) continue;
            valid[t] = true;
            dlibTrack[t] = landmarksAt(clip, Eigen::Index(t));
            const FrameParams start = model.project(dlibTrack[t], frames[t]);
            scoreFrame(model, fitter, frames[t], dlibTrack[t], start, p, projTrack[t]);
            if (withFit) scoreFrame(model, fitter, frames[t], dlibTrack[t], fitter.fit(frames[t], start).frame, f, fitTrack[t]);
        }
        addJitter(dlibTrack, valid, d);
        addJitter(projTrack, valid, p);
        if (withFit) addJitter(fitTrack, valid, f);
        std::lock_guard<std::mutex> lock(mu);
        proj.add(p), fit.add(f), dlib.add(d);
        progress.advance();
    });
    progress.finish();
    EvalFigures out;
    out.withFit = withFit;
    out.projection = proj.figures(model.pointCount());
    out.fit = fit.figures(model.pointCount());
    out.dlibJitter = dlib.accelTerms ? std::sqrt(dlib.sqAccel / double(dlib.accelTerms)) : 0;
    return out;
}

}  // namespace mp::face

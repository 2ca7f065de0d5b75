#include "synth/train.hpp"

#include <stdexcept>

#include "synth/front_end.hpp"

namespace mp::synth {

namespace {

const io::CorpusClip& clipWithFeatures(const io::Corpus& corpus, const std::string& id) {
    const io::CorpusClip* clip = corpus.find(id);
    if (!clip) throw std::invalid_argument("clip '" + id + "' is not in the corpus");
    if (clip->mfcc.rows() != clip->frames())
        throw std::invalid_argument("clip '" + id + "' has no MFCC features in the corpus");
    if (clip->aam.rows() != clip->frames())
        throw std::invalid_argument("clip '" + id + "' has no AAM parameters in the corpus (add them with "
                                    "`mouthpiece aam project`)");
    return *clip;
}

}  // namespace

audio::RunningCmvnParams cmvnPrior(const io::Corpus& corpus, const std::vector<std::string>& clipIds) {
    if (clipIds.empty()) throw std::invalid_argument("no training clips given");
    Eigen::Index rows = 0, dim = -1;
    for (const auto& id : clipIds) {
        const auto& c = clipWithFeatures(corpus, id);
        if (dim >= 0 && c.mfcc.cols() != dim) throw std::invalid_argument("clip '" + id + "' has another MFCC size");
        dim = c.mfcc.cols();
        rows += c.mfcc.rows();
    }
    Eigen::MatrixXf all(rows, dim);
    Eigen::Index r = 0;
    for (const auto& id : clipIds) {
        const auto& m = corpus.find(id)->mfcc;
        all.middleRows(r, m.rows()) = m;
        r += m.rows();
    }
    audio::RunningCmvnParams p;
    p.prior = audio::CmvnStats::of(all);
    return p;
}

TrainingSequences trainingSequences(const io::Corpus& corpus, const std::vector<std::string>& clipIds,
                                    const audio::RunningCmvnParams& cmvn, int minSegment) {
    TrainingSequences s;
    for (const auto& id : clipIds) {
        const auto& clip = clipWithFeatures(corpus, id);
        // The whole clip goes through the normaliser from its first frame, as a
        // live stream would; then it is cut where the face is not usable.
        const Eigen::MatrixXf y = normalizeRaw(clip.mfcc, cmvn);
        const Eigen::Index T = clip.frames();
        for (Eigen::Index t = 0; t < T;) {
            if (!clip.usable[t]) {
                ++s.droppedFrames;
                ++t;
                continue;
            }
            Eigen::Index end = t;
            while (end < T && clip.usable[end]) ++end;
            const Eigen::Index len = end - t;
            if (len >= minSegment) {
                s.audio.push_back(y.middleRows(t, len));
                s.visual.push_back(clip.aam.middleRows(t, len));
                s.clipOfSequence.push_back(id);
                s.frames += static_cast<int>(len);
            } else {
                s.droppedFrames += static_cast<int>(len);
            }
            t = end;
        }
    }
    if (s.audio.empty()) throw std::invalid_argument("no usable training frames in the chosen clips");
    return s;
}

Model modelFromSequences(const std::vector<Eigen::MatrixXf>& audio, const std::vector<Eigen::MatrixXf>& visual,
                         const aam::AamModel& aam, const TrainOptions& options, const gp::IterationCallback& callback) {
    if (visual.empty()) throw std::invalid_argument("no training sequences");
    if (visual.front().cols() != aam.paramCount())
        throw std::invalid_argument("the corpus AAM parameters (" + std::to_string(visual.front().cols()) +
                                    ") do not match the AAM (" + std::to_string(aam.paramCount()) + ")");
    const gp::SgplvmModel trained = gp::trainSgplvm(audio, visual, options.sgplvm, callback);
    Model m;
    m.sgplvm = gp::SgplvmInference::fromModel(trained, options.hmmStates);
    m.aam = aam;
    m.info["final_objective"] = std::to_string(trained.optimisation.objective);
    return m;
}

Model trainModel(const io::Corpus& corpus, const std::vector<std::string>& clipIds, const aam::AamModel& aam,
                 const TrainOptions& options, const gp::IterationCallback& callback) {
    if (corpus.mfccPreset != "model")
        throw std::invalid_argument("the corpus MFCC preset is '" + corpus.mfccPreset +
                                    "'; training needs the 'model' preset");
    const audio::RunningCmvnParams cmvn = cmvnPrior(corpus, clipIds);
    const TrainingSequences seqs = trainingSequences(corpus, clipIds, cmvn, options.minSegment);
    Model m = modelFromSequences(seqs.audio, seqs.visual, aam, options, callback);
    m.mfcc = audio::MfccConfig::model();
    m.cmvn = cmvn;
    std::string ids;
    for (const auto& id : clipIds) ids += (ids.empty() ? "" : ",") + id;
    m.info["training_clips"] = ids;
    m.info["training_frames"] = std::to_string(seqs.frames);
    m.info["aam_centring"] = corpus.aamCentring;
    return m;
}

}  // namespace mp::synth

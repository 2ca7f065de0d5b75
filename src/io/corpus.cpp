#include "io/corpus.hpp"

#include <cmath>
#include <stdexcept>

#include "common/text.hpp"

namespace mp::io {

namespace {

// The rules of a valid corpus live here; the Error type fits the direction
// (bad input to save vs a bad file on load).
template <class Error>
void checkCentring(const std::string& centring) {
    if (centring != "none" && centring != "clip")
        throw Error("corpus aam_centring must be 'none' or 'clip', not '" + centring + "'");
}

template <class Error>
void checkClip(const CorpusClip& c) {
    auto fail = [&](const std::string& what) { throw Error("corpus clip '" + c.id + "': " + what); };
    if (c.id.empty() || c.id.find_first_of(",/") != std::string::npos)
        throw Error("corpus clip id '" + c.id + "' must be non-empty and contain no ',' or '/'");
    const Eigen::Index T = c.frames();
    if (c.landmarks.cols() != 2 * kLandmarkPoints)
        fail("landmarks have " + std::to_string(c.landmarks.cols()) + " columns, expected " +
             std::to_string(2 * kLandmarkPoints));
    if (Eigen::Index(c.usable.size()) != T || Eigen::Index(c.detected.size()) != T)
        fail("usable/detected flags do not have one entry per frame (" + std::to_string(T) + ")");
    if (c.mfcc.size() && c.mfcc.rows() != T)
        fail("mfcc has " + std::to_string(c.mfcc.rows()) + " rows for " + std::to_string(T) + " frames");
    if (c.aam.size() && c.aam.rows() != T)
        fail("aam has " + std::to_string(c.aam.rows()) + " rows for " + std::to_string(T) + " frames");
    for (Eigen::Index t = 0; t < T; ++t) {
        if (c.usable[t] > 1 || c.detected[t] > 1) fail("flags must be 0 or 1 (frame " + std::to_string(t) + ")");
        if (c.detected[t] && !c.usable[t]) fail("frame " + std::to_string(t) + " is detected but not usable");
        if (c.usable[t] && !c.landmarks.row(t).allFinite())
            fail("frame " + std::to_string(t) + " is usable but its landmarks are not finite");
    }
}

}  // namespace

const CorpusClip* Corpus::find(const std::string& id) const {
    for (const auto& c : clips)
        if (c.id == id) return &c;
    return nullptr;
}

Container corpusToContainer(const Corpus& corpus) {
    Container c(kCorpusKind, kCorpusVersion);
    std::string ids;
    for (const auto& clip : corpus.clips) {
        checkClip<std::invalid_argument>(clip);
        if (corpus.find(clip.id) != &clip) throw std::invalid_argument("corpus clip '" + clip.id + "' appears twice");
        ids += (ids.empty() ? "" : ",") + clip.id;
        c.setMeta("source/" + clip.id, clip.source);
        c.putMatrix(clip.id + "/landmarks", clip.landmarks);
        c.putBytes(clip.id + "/usable", clip.usable);
        c.putBytes(clip.id + "/detected", clip.detected);
        if (clip.mfcc.size()) c.putMatrix(clip.id + "/mfcc", clip.mfcc);
        if (clip.aam.size()) c.putMatrix(clip.id + "/aam", clip.aam);
    }
    c.setMeta("clips", ids);
    c.setMeta("fps", std::to_string(corpus.fps));
    c.setMeta("video_width", std::to_string(corpus.videoWidth));
    c.setMeta("video_height", std::to_string(corpus.videoHeight));
    c.setMeta("mfcc_preset", corpus.mfccPreset);
    checkCentring<std::invalid_argument>(corpus.aamCentring);
    c.setMeta("aam_centring", corpus.aamCentring);
    return c;
}

Corpus corpusFromContainer(const Container& c) {
    c.requireKind(kCorpusKind, kCorpusVersion);
    Corpus corpus;
    corpus.fps = c.metaNumber("fps");
    corpus.videoWidth = static_cast<int>(c.metaNumber("video_width"));
    corpus.videoHeight = static_cast<int>(c.metaNumber("video_height"));
    corpus.mfccPreset = c.meta("mfcc_preset");
    if (c.hasMeta("aam_centring")) corpus.aamCentring = c.meta("aam_centring");
    checkCentring<FormatError>(corpus.aamCentring);
    if (!(corpus.fps > 0)) throw FormatError("corpus fps must be positive");
    for (const auto& id : splitTrimmed(c.meta("clips"), ',')) {
        CorpusClip clip;
        clip.id = id;
        clip.source = c.hasMeta("source/" + id) ? c.meta("source/" + id) : std::string();
        clip.landmarks = c.matrix(id + "/landmarks");
        clip.usable = c.bytes(id + "/usable");
        clip.detected = c.bytes(id + "/detected");
        if (c.has(id + "/mfcc")) clip.mfcc = c.matrix(id + "/mfcc");
        if (c.has(id + "/aam")) clip.aam = c.matrix(id + "/aam");
        checkClip<FormatError>(clip);
        if (corpus.find(id)) throw FormatError("corpus clip '" + id + "' appears twice");
        corpus.clips.push_back(std::move(clip));
    }
    return corpus;
}

void saveCorpus(const Corpus& corpus, const std::string& path) { corpusToContainer(corpus).save(path); }

Corpus loadCorpus(const std::string& path) { return corpusFromContainer(Container::load(path)); }

}  // namespace mp::io

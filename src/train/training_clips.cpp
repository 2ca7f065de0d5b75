#include "train/training_clips.hpp"

#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "host/parallel.hpp"
#include "media/audio_file.hpp"

namespace mp::train {

namespace {

AudioTrack track(const std::string& path) {
    media::AudioData a = media::readAudio(path);
    return {std::move(a.samples), a.sampleRate};
}

}  // namespace

std::vector<TrainingClip> loadTrainingClips(const io::Corpus& corpus, const std::vector<std::string>& ids,
                                            const VoiceSources& voices, const std::function<void()>& onClip) {
    std::vector<TrainingClip> clips(ids.size());
    for (size_t i = 0; i < ids.size(); ++i) {
        const io::CorpusClip* c = corpus.find(ids[i]);
        if (!c) throw std::invalid_argument("clip '" + ids[i] + "' is not in the corpus");
        if (c->aam.rows() != c->frames())
            throw std::invalid_argument("clip '" + ids[i] + "' has no AAM parameters in the corpus (add them with "
                                        "`mouthpiece aam project`)");
        if (c->source.empty()) throw std::invalid_argument("clip '" + ids[i] + "' has no source recording in the corpus");
        clips[i].id = ids[i];
        clips[i].aam = c->aam;
        for (Eigen::Index t = 0; t < c->frames(); ++t)
            if (!c->usable[size_t(t)]) clips[i].aam.row(t).setConstant(std::numeric_limits<float>::quiet_NaN());
        clips[i].landmarks = c->landmarks;
    }
    // Decoding is ffmpeg's work, one process per file: both cores.
    parallelFor(ids.size(), [&](size_t i) {
        const io::CorpusClip& c = *corpus.find(ids[i]);
        clips[i].audio.push_back(track(c.source));
        for (const auto& v : voices.voices) clips[i].audio.push_back(track(voices.directory + "/" + v + "/" + ids[i] + ".wav"));
        if (onClip) onClip();
    });
    return clips;
}

std::vector<std::string> voicesWithRole(const std::string& file, const std::string& role) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error(file + ": cannot be read");
    std::vector<std::string> out;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream fields(line);
        std::string voice, r;
        fields >> voice >> r;
        if (voice.empty()) continue;
        if (r.empty()) throw std::runtime_error(file + ": voice '" + voice + "' has no role");
        if (r != role) continue;
        for (char& ch : voice)
            if (ch == ':') ch = '-';
        out.push_back(voice);
    }
    return out;
}

}  // namespace mp::train

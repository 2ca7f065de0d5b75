#pragma once
// The material of training (native: it reads audio files): per corpus clip,
// the speaker's own recording (the clip's source video) and the text-to-
// speech voices saying the same words in the same time (tools/tts_voices.py:
// VOICES_DIR/<voice>/<clip>.wav), all aligned to the clip's video frames, with
// the clip's AAM parameters (NaN where the face is not usable) and tracked
// landmarks as targets.
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/corpus.hpp"

namespace mp::train {

struct AudioTrack {
    std::vector<float> samples;  // mono
    double sampleRate = 0;
};

struct TrainingClip {
    std::string id;
    std::vector<AudioTrack> audio;  // [0]: the speaker's own recording, then one per voice
    Eigen::MatrixXf aam;            // video frames x P; rows of unusable frames are NaN
    Eigen::MatrixXf landmarks;      // video frames x 136, tracked
    std::vector<int> visemes;       // per video frame (train/viseme_labels.hpp); empty: not labelled
};

struct VoiceSources {
    std::string directory;            // VOICES_DIR
    std::vector<std::string> voices;  // sub-directory names, e.g. "flite-rms"
};

// Throws std::invalid_argument naming the clip for a clip missing from the
// corpus or without AAM parameters, and std::runtime_error naming the file
// for audio that cannot be read. `onClip` (if set) is called after each clip.
std::vector<TrainingClip> loadTrainingClips(const io::Corpus& corpus, const std::vector<std::string>& ids,
                                            const VoiceSources& voices,
                                            const std::function<void()>& onClip = {});

// The voices of `file` (models/splits/voices.txt: "ENGINE:NAME ROLE" lines)
// with the given role, as directory names (ENGINE-NAME).
std::vector<std::string> voicesWithRole(const std::string& file, const std::string& role);

}  // namespace mp::train

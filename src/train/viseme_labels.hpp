#pragma once
// Frame-level viseme labels of a recording from its word alignment and a
// pronouncing dictionary: what the avatar channels' visemes learn from
// (synth/avatar.hpp) and are scored against (bench_stream).
//
// A word's phones come from the dictionary (CMU's, in ARPAbet, as Debian's
// pocketsphinx-en-us ships it; a one-letter word is spoken as its name, as in
// GRID: the dictionary's last variant, since CMU lists "a" first as AH) and
// share the word's span in proportion to a nominal length: 2 for a vowel, 1
// for a consonant. Phones map to the 15 Oculus visemes by the usual table
// (visemeOfPhone); HH takes the viseme of the phone after it, whose mouth
// shape it is spoken with. Silence and pauses ("sil", "sp") are sil.
#include <string>
#include <unordered_map>
#include <vector>

namespace mp::train {

struct TrainingClip;

// Where Debian's pocketsphinx-en-us installs CMU's dictionary.
constexpr const char* kDebianCmuDictionary = "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";

struct WordSpan {
    double start = 0, end = 0;  // seconds
    std::string word;
};

// A GRID alignment file: "START END WORD" lines, times in 1/25000 s.
// Throws std::runtime_error naming the file and line if it cannot be read.
std::vector<WordSpan> readWordAlignment(const std::string& path);

class Pronunciations {
public:
    // CMU dictionary format: "word PH PH ..." lines, variants as "word(2) ...",
    // stress digits allowed (AH0). Throws std::runtime_error naming the file.
    static Pronunciations load(const std::string& path);

    // The phones of a word (lower case), stress removed; nullptr if absent.
    const std::vector<std::string>* find(const std::string& word) const;

private:
    std::unordered_map<std::string, std::vector<std::string>> words_;
};

// Index into synth::kVisemeNames; -1 for HH (see above); throws
// std::invalid_argument for a phone not in ARPAbet.
int visemeOfPhone(const std::string& phone);

// The viseme at the centre of each of `frames` frames of `fps` Hz; frames
// past the last word are sil. Throws std::invalid_argument naming a word the
// dictionary lacks.
std::vector<int> visemeLabels(const std::vector<WordSpan>& words, const Pronunciations& dictionary, long frames,
                              double fps);

// Every clip's labels at its video frames from DIR/<id>.align; a clip
// without an alignment file is an error naming it.
void labelVisemes(std::vector<TrainingClip>& clips, const std::string& alignmentDir,
                  const Pronunciations& dictionary, double fps);

}  // namespace mp::train

#include "train/viseme_labels.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "synth/avatar.hpp"
#include "train/training_clips.hpp"

namespace mp::train {

namespace {

constexpr double kAlignmentUnitsPerSecond = 25000;  // GRID's: 1000 per 25 Hz video frame

int visemeNamed(const std::string& name) {
    for (int v = 0; v < synth::kVisemeCount; ++v)
        if (name == synth::kVisemeNames[size_t(v)]) return v;
    throw std::logic_error("no viseme " + name);
}

bool isVowel(const std::string& phone) { return std::string("AEIOU").find(phone[0]) != std::string::npos; }

}  // namespace

std::vector<WordSpan> readWordAlignment(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open the word alignment " + path);
    std::vector<WordSpan> words;
    int number = 0;
    for (std::string line; std::getline(in, line);) {
        ++number;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::istringstream fields(line);
        double start = 0, end = 0;
        WordSpan w;
        if (!(fields >> start >> end >> w.word) || !(start >= 0) || !(end >= start))
            throw std::runtime_error(path + ":" + std::to_string(number) + ": expected 'START END WORD' with 0 <= START <= END");
        w.start = start / kAlignmentUnitsPerSecond;
        w.end = end / kAlignmentUnitsPerSecond;
        words.push_back(std::move(w));
    }
    return words;
}

Pronunciations Pronunciations::load(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open the pronouncing dictionary " + path);
    Pronunciations d;
    int number = 0;
    for (std::string line; std::getline(in, line);) {
        ++number;
        std::istringstream fields(line);
        std::string word, phone;
        if (!(fields >> word) || word.rfind(";;;", 0) == 0) continue;
        std::vector<std::string> phones;
        while (fields >> phone) {
            while (!phone.empty() && std::isdigit(static_cast<unsigned char>(phone.back()))) phone.pop_back();
            phones.push_back(phone);
        }
        if (phones.empty()) throw std::runtime_error(path + ":" + std::to_string(number) + ": '" + word + "' has no phones");
        const auto paren = word.find('(');
        const bool variant = paren != std::string::npos;
        if (variant) word.resize(paren);
        std::transform(word.begin(), word.end(), word.begin(), [](unsigned char c) { return char(std::tolower(c)); });
        // First variant, except that a letter keeps its last (its name).
        if (!variant || word.size() == 1) d.words_[word] = std::move(phones);
    }
    if (d.words_.empty()) throw std::runtime_error(path + ": no pronunciations");
    return d;
}

const std::vector<std::string>* Pronunciations::find(const std::string& word) const {
    std::string w = word;
    std::transform(w.begin(), w.end(), w.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    const auto it = words_.find(w);
    return it == words_.end() ? nullptr : &it->second;
}

int visemeOfPhone(const std::string& phone) {
    static const std::unordered_map<std::string, std::string> table = {
        {"P", "PP"},  {"B", "PP"},  {"M", "PP"},  {"F", "FF"},  {"V", "FF"},  {"TH", "TH"}, {"DH", "TH"},
        {"T", "DD"},  {"D", "DD"},  {"K", "kk"},  {"G", "kk"},  {"NG", "kk"}, {"CH", "CH"}, {"JH", "CH"},
        {"SH", "CH"}, {"ZH", "CH"}, {"S", "SS"},  {"Z", "SS"},  {"N", "nn"},  {"L", "nn"},  {"R", "RR"},
        {"ER", "RR"}, {"AA", "aa"}, {"AE", "aa"}, {"AH", "aa"}, {"AW", "aa"}, {"AY", "aa"}, {"EH", "E"},
        {"EY", "E"},  {"IH", "ih"}, {"IY", "ih"}, {"Y", "ih"},  {"AO", "oh"}, {"OW", "oh"}, {"OY", "oh"},
        {"UH", "ou"}, {"UW", "ou"}, {"W", "ou"}};
    if (phone == "HH") return -1;
    const auto it = table.find(phone);
    if (it == table.end()) throw std::invalid_argument("'" + phone + "' is not an ARPAbet phone");
    return visemeNamed(it->second);
}

std::vector<int> visemeLabels(const std::vector<WordSpan>& words, const Pronunciations& dictionary, long frames,
                              double fps) {
    const int sil = visemeNamed("sil");
    std::vector<int> labels(size_t(std::max(0L, frames)), sil);
    for (const WordSpan& w : words) {
        if (w.word == "sil" || w.word == "sp") continue;
        const std::vector<std::string>* phones = dictionary.find(w.word);
        if (!phones) throw std::invalid_argument("the pronouncing dictionary has no '" + w.word + "'");
        std::vector<int> visemes(phones->size());
        std::vector<double> ends(phones->size());
        double total = 0;
        for (size_t k = 0; k < phones->size(); ++k) ends[k] = total += isVowel((*phones)[k]) ? 2 : 1;
        for (size_t k = phones->size(); k-- > 0;) {
            visemes[k] = visemeOfPhone((*phones)[k]);
            if (visemes[k] < 0) visemes[k] = k + 1 < visemes.size() ? visemes[k + 1] : sil;
        }
        // Frames whose centre falls inside the word.
        const long first = std::max(0L, long(std::ceil(w.start * fps - 0.5)));
        for (long t = first; t < frames; ++t) {
            const double centre = (double(t) + 0.5) / fps;
            if (centre >= w.end) break;
            const double at = (centre - w.start) / (w.end - w.start) * total;
            const size_t k = size_t(std::upper_bound(ends.begin(), ends.end(), at) - ends.begin());
            labels[size_t(t)] = visemes[std::min(k, visemes.size() - 1)];
        }
    }
    return labels;
}

void labelVisemes(std::vector<TrainingClip>& clips, const std::string& alignmentDir, const Pronunciations& dictionary,
                  double fps) {
    for (TrainingClip& c : clips) {
        const std::string path = alignmentDir + "/" + c.id + ".align";
        try {
            c.visemes = visemeLabels(readWordAlignment(path), dictionary, c.landmarks.rows(), fps);
        } catch (const std::invalid_argument& e) {
            throw std::runtime_error(path + ": " + e.what());
        }
    }
}

}  // namespace mp::train

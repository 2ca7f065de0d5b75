// Viseme labels (train/viseme_labels.hpp) of GRID's word alignments through
// CMU's dictionary (Debian's pocketsphinx-en-us): frames of a real clip
// worked out by hand, letters spoken as their names, HH taking the next
// phone's viseme, and the errors for what cannot be labelled.
#include <gtest/gtest.h>

#include <fstream>

#include "synth/avatar.hpp"
#include "test_paths.hpp"
#include "train/viseme_labels.hpp"
#include "viseme_test_util.hpp"

using namespace mp;

namespace {

std::vector<std::string> names(const std::vector<int>& labels) {
    std::vector<std::string> out;
    for (int v : labels) out.push_back(synth::kVisemeNames[size_t(v)]);
    return out;
}

}  // namespace

TEST(VisemeLabels, FramesOfARealClipAsWorkedOutByHand) {
    // bbaf2n: "sil" to 0.95 s, "bin" (B IH N) 0.95-1.18 s, "blue" (B L UW) 1.18-1.36 s, ...
    const auto words = train::readWordAlignment(test::sharedDir() + "/data/grid-s1/align/bbaf2n.align");
    ASSERT_EQ(words.size(), 8u);
    EXPECT_DOUBLE_EQ(words[1].start, 0.95);
    EXPECT_EQ(words[1].word, "bin");
    const std::vector<int> labels = train::visemeLabels(words, test::cmuDictionary(), 75, 25.0);
    ASSERT_EQ(labels.size(), 75u);
    // Frame centres 0.94 ... 1.18 s; "bin" shares its 0.23 s as 1 : 2 : 1 (a vowel counts double).
    const std::vector<int> frames(labels.begin() + 23, labels.begin() + 30);
    EXPECT_EQ(names(frames), (std::vector<std::string>{"sil", "PP", "ih", "ih", "ih", "nn", "PP"}));
    EXPECT_EQ(names({labels.front(), labels.back()}), (std::vector<std::string>{"sil", "sil"}));
}

TEST(VisemeLabels, LettersAreTheirNamesAndHhTakesTheNextPhonesViseme) {
    ASSERT_NE(test::cmuDictionary().find("A"), nullptr);
    EXPECT_EQ(*test::cmuDictionary().find("A"), (std::vector<std::string>{"EY"}));  // not the article's AH
    EXPECT_EQ(*test::cmuDictionary().find("h"), (std::vector<std::string>{"EY", "CH"}));
    // "how" (HH AW) over frame centres 0.02 ... 0.26 s, then silence.
    const std::vector<train::WordSpan> how = {{0.0, 0.3, "how"}};
    EXPECT_EQ(names(train::visemeLabels(how, test::cmuDictionary(), 9, 25.0)),
              (std::vector<std::string>{"aa", "aa", "aa", "aa", "aa", "aa", "aa", "sil", "sil"}));
}

TEST(VisemeLabels, WhatCannotBeLabelledIsAnErrorNamingIt) {
    EXPECT_THROW(train::visemeOfPhone("QX"), std::invalid_argument);
    const std::vector<train::WordSpan> unknown = {{0.0, 0.3, "mouthpiecery"}};
    try {
        train::visemeLabels(unknown, test::cmuDictionary(), 10, 25.0);
        FAIL() << "no error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("mouthpiecery"), std::string::npos) << e.what();
    }
    const std::string bad = std::string(MP_BINARY_DIR) + "/bad.align";
    std::ofstream(bad) << "0 100 sil\n200 150 bin\n";
    try {
        train::readWordAlignment(bad);
        FAIL() << "no error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("bad.align:2"), std::string::npos) << e.what();
    }
    EXPECT_THROW(train::Pronunciations::load(std::string(MP_BINARY_DIR) + "/no-such.dict"), std::runtime_error);
}

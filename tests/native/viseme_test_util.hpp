#pragma once
// CMU's pronouncing dictionary (Debian's pocketsphinx-en-us), loaded once per
// test binary: the viseme-label and avatar tests share it.
#include "train/viseme_labels.hpp"

namespace mp::test {

inline const train::Pronunciations& cmuDictionary() {
    static const auto d = train::Pronunciations::load(train::kDebianCmuDictionary);
    return d;
}

}  // namespace mp::test

#pragma once
// Which clips of a corpus a command uses: all of them, a list file (one id per
// line, '#' comments), or a comma-separated list.
#include <string>
#include <vector>

#include "io/corpus.hpp"

namespace mp::cli {

std::vector<std::string> readClipList(const std::string& path);
// --clips FILE or --clip-ids a,b,c (or all clips of the corpus); --first N keeps
// the first N. Throws UsageError for an id the corpus lacks.
std::vector<std::string> selectClips(const io::Corpus& corpus, const std::string& listFile,
                                     const std::string& ids, long first);

}  // namespace mp::cli

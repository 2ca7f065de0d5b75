#pragma once
// Small string helpers for lists given on command lines, in list files and in
// container metadata (clip ids, method names).
#include <string>
#include <vector>

namespace mp {

// `s` without leading and trailing spaces, tabs and carriage returns.
std::string trim(const std::string& s);

// The fields of `text` between `sep`s, each trimmed; empty fields are dropped.
std::vector<std::string> splitTrimmed(const std::string& text, char sep);

}  // namespace mp

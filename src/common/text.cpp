#include "common/text.hpp"

namespace mp {

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return "";
    return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::vector<std::string> splitTrimmed(const std::string& text, char sep) {
    std::vector<std::string> out;
    for (size_t start = 0; start <= text.size();) {
        const size_t end = std::min(text.find(sep, start), text.size());
        std::string field = trim(text.substr(start, end - start));
        if (!field.empty()) out.push_back(std::move(field));
        start = end + 1;
    }
    return out;
}

}  // namespace mp

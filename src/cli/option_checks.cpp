#include "cli/option_checks.hpp"

#include <cstdio>
#include <cstdlib>
#include <utility>
#include <vector>

namespace mp::cli {
namespace {

std::string numberText(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

// A number for which `ok` holds; `rule` describes it ("> 0") in --help and errors.
template <class Ok>
CLI::Validator numberCheck(const std::string& rule, Ok ok) {
    return CLI::Validator(
        [rule, ok](std::string& value) -> std::string {
            char* end = nullptr;
            const double v = std::strtod(value.c_str(), &end);
            if (end == value.c_str() || *end) return "expects a number, got '" + value + "'";
            return ok(v) ? "" : "must be " + rule + ", got " + value;
        },
        rule);
}

// CLI11 gives an option's metavariable and its validators' descriptions as
// one string, "Q:>= 1"; apart, the first goes after the option's name and
// the rest after its description.
std::pair<std::string, std::string> metavarAndRules(const CLI::Option* opt) {
    const std::string full = opt->get_type_name();
    const size_t colon = full.find(':');
    if (colon == std::string::npos) return {full, ""};
    std::string rules = full.substr(colon + 1);
    for (size_t at; (at = rules.find(':')) != std::string::npos;) rules.replace(at, 1, "; ");
    return {full.substr(0, colon), rules};
}

bool isFlag(const CLI::Option* opt) { return opt->get_expected_max() == 0; }

}  // namespace

CLI::Validator atLeast(double min) {
    return numberCheck(">= " + numberText(min), [min](double v) { return v >= min; });
}

CLI::Validator between(double min, double max) {
    return numberCheck("in " + numberText(min) + ".." + numberText(max), [min, max](double v) { return v >= min && v <= max; });
}

CLI::Validator positive() {
    return numberCheck("> 0", [](double v) { return v > 0; });
}

CLI::Validator fraction() {
    return numberCheck("in (0, 1]", [](double v) { return v > 0 && v <= 1; });
}

std::string HelpFormatter::make_option_opts(const CLI::Option* opt) const {
    if (isFlag(opt)) return "";
    std::string s;
    if (opt->nonpositional()) s += " " + metavarAndRules(opt).first;
    if (opt->get_expected_max() == CLI::detail::expected_max_vector_size) s += " ...";
    if (opt->get_required()) s += " (required)";
    return s;
}

std::string HelpFormatter::make_option_desc(const CLI::Option* opt) const {
    std::vector<std::string> notes;
    if (!isFlag(opt)) {
        if (const std::string rules = metavarAndRules(opt).second; !rules.empty()) notes.push_back(rules);
        if (!opt->get_default_str().empty()) notes.push_back("default " + opt->get_default_str());
    }
    for (const CLI::Option* other : opt->get_excludes()) notes.push_back("not with " + other->get_name());
    for (const CLI::Option* other : opt->get_needs()) notes.push_back("needs " + other->get_name());
    std::string s = opt->get_description();
    for (size_t i = 0; i < notes.size(); ++i) s += (i ? "; " : " (") + notes[i];
    return notes.empty() ? s : s + ")";
}

}  // namespace mp::cli

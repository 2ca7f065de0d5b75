#pragma once
// Checks and help layout shared by every subcommand's options (CLI11), so
// that a bad value is refused while parsing with a message naming the option
// and the rule, and --help states each option's rule and default.
#include <functional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

namespace mp::cli {

// A number >= min (integers and reals alike), a number > 0, a fraction in (0, 1].
CLI::Validator atLeast(double min);
CLI::Validator between(double min, double max);  // min <= number <= max
CLI::Validator positive();
CLI::Validator fraction();

// A name the library's own parser accepts (its std::invalid_argument message
// is the error); `description` names the choices for --help, e.g. "kaldi|model".
template <class Parse>
CLI::Validator parsedBy(Parse parse, const std::string& description) {
    return CLI::Validator(
        [parse](std::string& value) -> std::string {
            try {
                parse(value);
                return "";
            } catch (const std::invalid_argument& e) {
                return e.what();
            }
        },
        description);
}

// --help with the metavariable after each option and, after its
// description, its rule, default and exclusions:
//   --latent Q                  latent dimension (>= 1; default 8)
class HelpFormatter : public CLI::Formatter {
public:
    std::string make_option_opts(const CLI::Option* opt) const override;
    std::string make_option_desc(const CLI::Option* opt) const override;
};

}  // namespace mp::cli

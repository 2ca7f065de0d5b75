#pragma once
// A small argument parser shared by every subcommand: positional arguments,
// `--name value` / `--name=value` options, boolean flags and generated --help.
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace mp::cli {

// Thrown for a bad command line; main() prints it with the usage hint.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class Args {
public:
    Args(std::string command, std::string summary);

    // Declarations (call before parse()).
    Args& positional(const std::string& name, const std::string& help, bool repeated = false);
    Args& option(const std::string& name, const std::string& metavar, const std::string& help,
                 std::optional<std::string> defaultValue = std::nullopt, char shortName = 0);
    Args& flag(const std::string& name, const std::string& help, char shortName = 0);

    // Returns false when --help was asked for (help already printed).
    bool parse(int argc, char** argv);

    const std::string& get(const std::string& name) const;   // option or first positional
    bool has(const std::string& name) const;                 // option given or defaulted
    bool flagSet(const std::string& name) const;
    const std::vector<std::string>& positionals(const std::string& name) const;
    double getDouble(const std::string& name) const;
    long getInt(const std::string& name) const;

    std::string help() const;

private:
    struct Opt {
        std::string name, metavar, help;
        std::optional<std::string> def;
        char shortName = 0;
        bool isFlag = false;
    };
    struct Pos {
        std::string name, help;
        bool repeated = false;
    };
    const Opt* find(const std::string& name) const;
    const Opt* findShort(char c) const;

    std::string command_, summary_;
    std::vector<Opt> opts_;
    std::vector<Pos> pos_;
    std::map<std::string, std::string> values_;
    std::map<std::string, bool> flags_;
    std::map<std::string, std::vector<std::string>> posValues_;
};

}  // namespace mp::cli

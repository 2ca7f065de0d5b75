#include "cli/args.hpp"

#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace mp::cli {

Args::Args(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary)) {
    flag("help", "show this help and exit", 'h');
}

Args& Args::positional(const std::string& name, const std::string& help, bool repeated) {
    pos_.push_back({name, help, repeated});
    return *this;
}

Args& Args::option(const std::string& name, const std::string& metavar, const std::string& help,
                   std::optional<std::string> defaultValue, char shortName) {
    opts_.push_back({name, metavar, help, std::move(defaultValue), shortName, false});
    return *this;
}

Args& Args::flag(const std::string& name, const std::string& help, char shortName) {
    opts_.push_back({name, "", help, std::nullopt, shortName, true});
    return *this;
}

const Args::Opt* Args::find(const std::string& name) const {
    for (const auto& o : opts_)
        if (o.name == name) return &o;
    return nullptr;
}

const Args::Opt* Args::findShort(char c) const {
    for (const auto& o : opts_)
        if (o.shortName == c) return &o;
    return nullptr;
}

bool Args::parse(int argc, char** argv) {
    std::vector<std::string> loose;
    for (int i = 0; i < argc; ++i) {
        std::string a = argv[i];
        const Opt* o = nullptr;
        std::optional<std::string> inlineValue;
        if (a.size() > 2 && a.rfind("--", 0) == 0) {
            std::string name = a.substr(2);
            if (auto eq = name.find('='); eq != std::string::npos) {
                inlineValue = name.substr(eq + 1);
                name = name.substr(0, eq);
            }
            o = find(name);
            if (!o) throw UsageError("unknown option --" + name);
        } else if (a.size() == 2 && a[0] == '-' && a[1] != '-') {
            o = findShort(a[1]);
            if (!o) throw UsageError("unknown option " + a);
        } else if (a == "--") {
            for (++i; i < argc; ++i) loose.push_back(argv[i]);
            break;
        } else {
            loose.push_back(a);
            continue;
        }
        if (o->isFlag) {
            if (inlineValue) throw UsageError("--" + o->name + " takes no value");
            flags_[o->name] = true;
        } else if (inlineValue) {
            values_[o->name] = *inlineValue;
        } else {
            if (i + 1 >= argc) throw UsageError("--" + o->name + " needs a value (" + o->metavar + ")");
            values_[o->name] = argv[++i];
        }
    }
    if (flagSet("help")) {
        std::fputs(help().c_str(), stdout);
        return false;
    }
    size_t k = 0;
    for (const auto& p : pos_) {
        if (p.repeated) {
            while (k < loose.size()) posValues_[p.name].push_back(loose[k++]);
            if (posValues_[p.name].empty()) throw UsageError("missing " + p.name);
        } else {
            if (k >= loose.size()) throw UsageError("missing " + p.name);
            posValues_[p.name].push_back(loose[k++]);
        }
    }
    if (k < loose.size()) throw UsageError("unexpected argument '" + loose[k] + "'");
    for (const auto& o : opts_)
        if (!o.isFlag && o.def && !values_.count(o.name)) values_[o.name] = *o.def;
    return true;
}

const std::string& Args::get(const std::string& name) const {
    if (auto it = values_.find(name); it != values_.end()) return it->second;
    if (auto it = posValues_.find(name); it != posValues_.end() && !it->second.empty())
        return it->second.front();
    throw UsageError("missing --" + name);
}

bool Args::has(const std::string& name) const {
    return values_.count(name) || posValues_.count(name);
}

bool Args::flagSet(const std::string& name) const {
    auto it = flags_.find(name);
    return it != flags_.end() && it->second;
}

const std::vector<std::string>& Args::positionals(const std::string& name) const {
    static const std::vector<std::string> none;
    auto it = posValues_.find(name);
    return it == posValues_.end() ? none : it->second;
}

double Args::getDouble(const std::string& name) const {
    const std::string& v = get(name);
    char* end = nullptr;
    double d = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end) throw UsageError("--" + name + " expects a number, got '" + v + "'");
    return d;
}

long Args::getInt(const std::string& name) const {
    const std::string& v = get(name);
    char* end = nullptr;
    long n = std::strtol(v.c_str(), &end, 10);
    if (end == v.c_str() || *end) throw UsageError("--" + name + " expects an integer, got '" + v + "'");
    return n;
}

std::string Args::help() const {
    std::ostringstream s;
    s << "usage: mouthpiece " << command_;
    for (const auto& p : pos_) s << ' ' << p.name << (p.repeated ? "..." : "");
    s << " [options]\n\n" << summary_ << "\n";
    if (!pos_.empty()) {
        s << "\narguments:\n";
        for (const auto& p : pos_) s << "  " << p.name << "\n      " << p.help << "\n";
    }
    s << "\noptions:\n";
    for (const auto& o : opts_) {
        s << "  ";
        if (o.shortName) s << '-' << o.shortName << ", ";
        s << "--" << o.name;
        if (!o.isFlag) s << ' ' << o.metavar;
        s << "\n      " << o.help;
        if (o.def) s << " (default: " << *o.def << ")";
        s << "\n";
    }
    return s.str();
}

}  // namespace mp::cli

#include "io/json.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace mp::io {
namespace {

const char* typeName(Json::Type t) {
    switch (t) {
        case Json::Type::Null: return "null";
        case Json::Type::Bool: return "a boolean";
        case Json::Type::Number: return "a number";
        case Json::Type::String: return "a string";
        case Json::Type::Array: return "an array";
        case Json::Type::Object: return "an object";
    }
    return "?";
}

void require(const Json& j, Json::Type t) {
    if (j.type() != t)
        throw JsonError(std::string("JSON: expected ") + typeName(t) + ", found " + typeName(j.type()));
}

void appendString(std::string& out, const std::string& s) {
    out += '"';
    for (const unsigned char c : s) {
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            default:
                if (c < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", c);
                    out += buf;
                } else {
                    out += char(c);
                }
        }
    }
    out += '"';
}

void appendNumber(std::string& out, double d) {
    if (!std::isfinite(d)) {
        out += "null";
        return;
    }
    char buf[32];
    // Shortest of %.15g / %.17g that reads back exactly.
    std::snprintf(buf, sizeof buf, "%.15g", d);
    if (std::strtod(buf, nullptr) != d) std::snprintf(buf, sizeof buf, "%.17g", d);
    out += buf;
}

void appendUtf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
        out += char(cp);
    } else if (cp < 0x800) {
        out += char(0xC0 | (cp >> 6));
        out += char(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        out += char(0xE0 | (cp >> 12));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    } else {
        out += char(0xF0 | (cp >> 18));
        out += char(0x80 | ((cp >> 12) & 0x3F));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    }
}

class Parser {
public:
    explicit Parser(const std::string& s) : s_(s) {}

    Json document() {
        Json v = value(0);
        skipSpace();
        if (pos_ != s_.size()) fail("unexpected text after the value");
        return v;
    }

private:
    [[noreturn]] void fail(const std::string& what) const {
        throw JsonError("JSON parse error at byte " + std::to_string(pos_) + ": " + what);
    }
    void skipSpace() {
        while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\n' || s_[pos_] == '\r' || s_[pos_] == '\t'))
            ++pos_;
    }
    bool consume(char c) {
        skipSpace();
        if (pos_ < s_.size() && s_[pos_] == c) return ++pos_, true;
        return false;
    }
    void expect(char c) {
        if (!consume(c)) fail(std::string("expected '") + c + "'");
    }
    bool literal(const char* word) {
        const std::string w(word);
        if (s_.compare(pos_, w.size(), w) != 0) return false;
        pos_ += w.size();
        return true;
    }

    Json value(int depth) {
        if (depth > 200) fail("nesting too deep");
        skipSpace();
        if (pos_ >= s_.size()) fail("unexpected end of input");
        const char c = s_[pos_];
        if (c == '{') return object(depth);
        if (c == '[') return array(depth);
        if (c == '"') return Json(string());
        if (literal("true")) return Json(true);
        if (literal("false")) return Json(false);
        if (literal("null")) return Json();
        return Json(number());
    }

    Json object(int depth) {
        ++pos_;
        Json o = Json::object();
        if (consume('}')) return o;
        do {
            skipSpace();
            if (pos_ >= s_.size() || s_[pos_] != '"') fail("expected a key");
            std::string key = string();
            if (o.has(key)) fail("duplicate key '" + key + "'");
            expect(':');
            o.set(key, value(depth + 1));
        } while (consume(','));
        expect('}');
        return o;
    }

    Json array(int depth) {
        ++pos_;
        Json a = Json::array();
        if (consume(']')) return a;
        do a.push(value(depth + 1));
        while (consume(','));
        expect(']');
        return a;
    }

    unsigned hex4() {
        if (pos_ + 4 > s_.size()) fail("short \\u escape");
        unsigned v = 0;
        for (int i = 0; i < 4; ++i) {
            const char h = s_[pos_++];
            v <<= 4;
            if (h >= '0' && h <= '9') v |= unsigned(h - '0');
            else if (h >= 'a' && h <= 'f') v |= unsigned(h - 'a' + 10);
            else if (h >= 'A' && h <= 'F') v |= unsigned(h - 'A' + 10);
            else fail("bad \\u escape");
        }
        return v;
    }

    std::string string() {
        ++pos_;  // opening quote
        std::string out;
        while (true) {
            if (pos_ >= s_.size()) fail("unterminated string");
            const char c = s_[pos_++];
            if (c == '"') return out;
            if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
            if (c != '\\') {
                out += c;
                continue;
            }
            if (pos_ >= s_.size()) fail("unterminated escape");
            const char e = s_[pos_++];
            switch (e) {
                case '"': out += '"'; break;
                case '\\': out += '\\'; break;
                case '/': out += '/'; break;
                case 'b': out += '\b'; break;
                case 'f': out += '\f'; break;
                case 'n': out += '\n'; break;
                case 'r': out += '\r'; break;
                case 't': out += '\t'; break;
                case 'u': {
                    unsigned cp = hex4();
                    if (cp >= 0xD800 && cp < 0xDC00 && s_.compare(pos_, 2, "\\u") == 0) {
                        pos_ += 2;
                        const unsigned lo = hex4();
                        if (lo < 0xDC00 || lo >= 0xE000) fail("bad surrogate pair");
                        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                    }
                    appendUtf8(out, cp);
                    break;
                }
                default: fail(std::string("bad escape \\") + e);
            }
        }
    }

    double number() {
        const size_t start = pos_;
        if (pos_ < s_.size() && s_[pos_] == '-') ++pos_;
        auto digits = [&] {
            const size_t from = pos_;
            while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') ++pos_;
            return pos_ > from;
        };
        if (!digits()) fail("expected a value");
        if (pos_ < s_.size() && s_[pos_] == '.' && (++pos_, !digits())) fail("digits expected after '.'");
        if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
            ++pos_;
            if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) ++pos_;
            if (!digits()) fail("digits expected in the exponent");
        }
        return std::strtod(s_.substr(start, pos_ - start).c_str(), nullptr);
    }

    const std::string& s_;
    size_t pos_ = 0;
};

}  // namespace

Json Json::array(std::vector<Json> items) {
    Json j;
    j.type_ = Type::Array;
    j.items_ = std::move(items);
    return j;
}

Json Json::object(Members members) {
    Json j;
    j.type_ = Type::Object;
    j.members_ = std::move(members);
    return j;
}

bool Json::boolean() const {
    require(*this, Type::Bool);
    return bool_;
}

double Json::number() const {
    if (type_ == Type::Null) return std::numeric_limits<double>::quiet_NaN();
    require(*this, Type::Number);
    return number_;
}

const std::string& Json::string() const {
    require(*this, Type::String);
    return string_;
}

const std::vector<Json>& Json::items() const {
    require(*this, Type::Array);
    return items_;
}

const Json::Members& Json::members() const {
    require(*this, Type::Object);
    return members_;
}

Json& Json::set(const std::string& key, Json value) {
    require(*this, Type::Object);
    for (auto& m : members_)
        if (m.first == key) return m.second = std::move(value);
    members_.emplace_back(key, std::move(value));
    return members_.back().second;
}

bool Json::has(const std::string& key) const {
    require(*this, Type::Object);
    for (const auto& m : members_)
        if (m.first == key) return true;
    return false;
}

const Json& Json::at(const std::string& key) const {
    require(*this, Type::Object);
    for (const auto& m : members_)
        if (m.first == key) return m.second;
    throw JsonError("JSON: no key '" + key + "'");
}

Json& Json::push(Json value) {
    require(*this, Type::Array);
    items_.push_back(std::move(value));
    return items_.back();
}

size_t Json::size() const {
    if (type_ == Type::Object) return members_.size();
    require(*this, Type::Array);
    return items_.size();
}

const Json& Json::operator[](size_t i) const {
    require(*this, Type::Array);
    if (i >= items_.size()) throw JsonError("JSON: index " + std::to_string(i) + " out of range");
    return items_[i];
}

void Json::dumpTo(std::string& out, int indent, int depth) const {
    auto newline = [&](int d) {
        if (indent <= 0) return;
        out += '\n';
        out.append(size_t(indent * d), ' ');
    };
    switch (type_) {
        case Type::Null: out += "null"; break;
        case Type::Bool: out += bool_ ? "true" : "false"; break;
        case Type::Number: appendNumber(out, number_); break;
        case Type::String: appendString(out, string_); break;
        case Type::Array: {
            // Arrays of plain values stay on one line: matrices read row by row.
            bool flat = true;
            for (const auto& v : items_) flat = flat && v.type_ != Type::Array && v.type_ != Type::Object;
            out += '[';
            for (size_t i = 0; i < items_.size(); ++i) {
                if (i) out += indent > 0 && flat ? ", " : ",";
                if (!flat) newline(depth + 1);
                items_[i].dumpTo(out, indent, depth + 1);
            }
            if (!flat && !items_.empty()) newline(depth);
            out += ']';
            break;
        }
        case Type::Object: {
            out += '{';
            for (size_t i = 0; i < members_.size(); ++i) {
                if (i) out += ',';
                newline(depth + 1);
                appendString(out, members_[i].first);
                out += indent > 0 ? ": " : ":";
                members_[i].second.dumpTo(out, indent, depth + 1);
            }
            if (!members_.empty()) newline(depth);
            out += '}';
            break;
        }
    }
}

std::string Json::dump(int indent) const {
    std::string out;
    dumpTo(out, indent, 0);
    return out;
}

Json Json::parse(const std::string& text) { return Parser(text).document(); }

}  // namespace mp::io

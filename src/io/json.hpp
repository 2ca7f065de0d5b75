#pragma once
// A small JSON value with a strict parser and a printer, for result files
// (evaluation results, resumable run records). Objects keep their keys in
// insertion order so files read like they were written. Non-finite numbers
// are printed as null (JSON has no NaN).
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mp::io {

struct JsonError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class Json {
public:
    enum class Type { Null, Bool, Number, String, Array, Object };
    using Members = std::vector<std::pair<std::string, Json>>;

    Json() = default;  // null
    Json(std::nullptr_t) {}
    Json(bool b) : type_(Type::Bool), bool_(b) {}
    Json(double d) : type_(Type::Number), number_(d) {}
    Json(int i) : Json(double(i)) {}
    Json(long i) : Json(double(i)) {}
    Json(unsigned long i) : Json(double(i)) {}
    Json(unsigned long long i) : Json(double(i)) {}
    Json(const char* s) : type_(Type::String), string_(s) {}
    Json(std::string s) : type_(Type::String), string_(std::move(s)) {}
    static Json array(std::vector<Json> items = {});
    static Json object(Members members = {});
    template <class T>
    static Json arrayOf(const std::vector<T>& items) {
        Json a = array();
        for (const auto& x : items) a.push(Json(x));
        return a;
    }

    Type type() const { return type_; }
    bool isNull() const { return type_ == Type::Null; }
    bool isNumber() const { return type_ == Type::Number; }
    bool isObject() const { return type_ == Type::Object; }
    bool isArray() const { return type_ == Type::Array; }

    // Accessors throw JsonError naming the expected type; number() of null is NaN
    // (how non-finite numbers come back).
    bool boolean() const;
    double number() const;
    const std::string& string() const;
    const std::vector<Json>& items() const;
    const Members& members() const;

    // Objects: set replaces an existing key; at throws JsonError naming a missing key.
    Json& set(const std::string& key, Json value);
    bool has(const std::string& key) const;
    const Json& at(const std::string& key) const;
    // Arrays.
    Json& push(Json value);
    size_t size() const;  // items of an array or members of an object
    const Json& operator[](size_t i) const;

    // indent 0: one line; otherwise pretty-printed with that many spaces.
    std::string dump(int indent = 0) const;
    // Throws JsonError with the byte offset of the problem.
    static Json parse(const std::string& text);

private:
    void dumpTo(std::string& out, int indent, int depth) const;
    Type type_ = Type::Null;
    bool bool_ = false;
    double number_ = 0;
    std::string string_;
    std::vector<Json> items_;
    Members members_;
};

}  // namespace mp::io

#include "io/checked.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace mp::io {

namespace {

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

std::string extentText(const Extent& e) {
    if (e.lo == e.hi) return std::to_string(e.lo) + (e.why.empty() ? "" : " (" + e.why + ")");
    if (e.lo == 0) return "at most " + std::to_string(e.hi);
    return std::to_string(e.lo) + ".." + std::to_string(e.hi);
}

bool isFloat(DType t) { return t == DType::F32 || t == DType::F64; }

}  // namespace

int64_t checkedMul(int64_t a, int64_t b, const std::string& what, int64_t limit) {
    if (a < 0 || b < 0) throw FormatError(what + ": negative size");
    if (a != 0 && b > limit / a)
        throw FormatError(what + ": " + std::to_string(a) + " x " + std::to_string(b) + " is too large (limit " +
                          std::to_string(limit) + ")");
    return a * b;
}

int64_t checkedAdd(int64_t a, int64_t b, const std::string& what, int64_t limit) {
    if (a < 0 || b < 0) throw FormatError(what + ": negative size");
    if (a > limit - b)
        throw FormatError(what + ": " + std::to_string(a) + " + " + std::to_string(b) + " is too large (limit " +
                          std::to_string(limit) + ")");
    return a + b;
}

std::string shapeText(const std::vector<uint64_t>& shape) {
    if (shape.empty()) return "a scalar";
    std::string s;
    for (size_t i = 0; i < shape.size(); ++i) s += (i ? " x " : "") + std::to_string(shape[i]);
    return s;
}

void requireFinite(const Array& a, const std::string& name) {
    const uint64_t n = a.bytes.size() / dtypeSize(a.dtype);
    const uint8_t* p = a.bytes.data();
    for (uint64_t i = 0; i < n; ++i) {
        double v;
        if (a.dtype == DType::F32) {
            float f;
            std::memcpy(&f, p + 4 * i, 4);
            v = f;
        } else if (a.dtype == DType::F64) {
            std::memcpy(&v, p + 8 * i, 8);
            // Finite as a double but not as the float it becomes: as bad.
            if (std::isfinite(v) && std::abs(v) > double(std::numeric_limits<float>::max())) v = HUGE_VAL;
        } else {
            return;
        }
        if (!std::isfinite(v))
            throw FormatError("'" + name + "' element " + std::to_string(i) + " is " + num(v) +
                              ": every value must be finite");
    }
}

[[noreturn]] void Fields::fail(const std::string& name, const std::string& why) const {
    throw FormatError("'" + full(name) + "' " + why);
}

const std::string& Fields::text(const std::string& key) const { return c_.meta(full(key)); }

double Fields::real(const std::string& key, double lo, double hi) const {
    const std::string& v = c_.meta(full(key));
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (v.empty() || end == v.c_str() || *end) fail(key, "is not a number: '" + v.substr(0, 40) + "'");
    if (!std::isfinite(d)) fail(key, "is " + v.substr(0, 40) + ": it must be finite");
    if (!(d >= lo && d <= hi)) fail(key, "is " + v.substr(0, 40) + ", outside " + num(lo) + ".." + num(hi));
    return d;
}

int64_t Fields::integer(const std::string& key, int64_t lo, int64_t hi) const {
    const double d = real(key, double(lo), double(hi));
    if (d != std::floor(d)) fail(key, "is " + num(d) + ": it must be a whole number");
    return int64_t(d);
}

bool Fields::flag(const std::string& key) const { return integer(key, 0, 1) != 0; }

const Array& Fields::array(const std::string& name, std::vector<Extent> dims) const {
    const Array& a = c_.array(full(name));
    if (a.shape.size() != dims.size())
        fail(name, "is " + shapeText(a.shape) + ": expected a " + std::to_string(dims.size()) + "-D array");
    int64_t count = 1;
    for (size_t i = 0; i < dims.size(); ++i) {
        const uint64_t d = a.shape[i];
        const Extent& e = dims[i];
        if (d > uint64_t(e.hi) || int64_t(d) < e.lo)
            fail(name, "has " + std::to_string(d) + (i == 0 ? " rows" : i == 1 ? " columns" : " in dimension " +
                                                                                     std::to_string(i)) +
                           ", expected " + extentText(e));
        count = checkedMul(count, int64_t(d), "'" + full(name) + "' element count", kMaxArrayElements);
    }
    return a;
}

Eigen::MatrixXf Fields::matrix(const std::string& name, const Extent& rows, const Extent& cols) const {
    const Array& a = array(name, {rows, cols});
    if (!isFloat(a.dtype)) fail(name, std::string("has dtype ") + dtypeName(a.dtype) + ", expected f32 or f64");
    requireFinite(a, full(name));
    return c_.matrix(full(name));
}

Eigen::VectorXf Fields::vector(const std::string& name, const Extent& n) const {
    const Array& a = array(name, {n});
    if (!isFloat(a.dtype)) fail(name, std::string("has dtype ") + dtypeName(a.dtype) + ", expected f32 or f64");
    requireFinite(a, full(name));
    return c_.vector(full(name));
}

std::vector<int32_t> Fields::ints(const std::string& name, const Extent& n, std::vector<int64_t> trailing, int64_t lo,
                                  int64_t hi) const {
    std::vector<Extent> dims{n};
    for (int64_t t : trailing) dims.push_back(Extent::exactly(t));
    const Array& a = array(name, dims);
    if (a.dtype != DType::I32) fail(name, std::string("has dtype ") + dtypeName(a.dtype) + ", expected i32");
    std::vector<int32_t> v = c_.ints(full(name));
    for (size_t i = 0; i < v.size(); ++i)
        if (v[i] < lo || v[i] > hi)
            fail(name, "element " + std::to_string(i) + " is " + std::to_string(v[i]) + ", outside " +
                           std::to_string(lo) + ".." + std::to_string(hi));
    return v;
}

int64_t Fields::intScalar(const std::string& name, int64_t lo, int64_t hi) const {
    return ints(name, Extent::exactly(1), {}, lo, hi)[0];
}

}  // namespace mp::io

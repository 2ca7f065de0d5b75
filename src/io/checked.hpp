#pragma once
// Checked reading of containers that may come from strangers. A checksum only
// proves a file is intact, not that it is sane: every loader reads its
// metadata and arrays through these helpers, which check each value against a
// range and each array's dtype, rank, dimensions and element count against
// what the loader expects (and against hard limits) before anything is
// allocated, and that every float is finite. A refusal is an io::FormatError
// naming the field and why:
//
//     io::Fields f(c, "gp/visual/");
//     const int q = f.integer("kernel/input_dim", 1, io::kMaxLatentDim);   // metadata or a 1-element i32 array
//     Eigen::MatrixXf S = f.matrix("support", io::Extent::upTo(io::kMaxSupport), io::Extent::exactly(q, "input_dim"));
//     Eigen::MatrixXf A = f.matrix("alpha", io::Extent::exactly(S.rows(), "support rows"), io::Extent::upTo(4096));
//     std::vector<int32_t> tri = f.ints("triangles", io::Extent::upTo(1 << 16), {3}, 0, points - 1);
//
// Sizes are int64 throughout and multiplied with checkedMul, so no file value
// can overflow an int (or a 32-bit size_t in WASM) on the way in.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "io/container.hpp"

namespace mp::io {

// Hard limits on what a loader accepts: far above any model this project
// makes, far below what would exhaust a browser tab.
// (kMaxContainerBytes, the limit on a whole file, is in io/container.hpp.)
constexpr int64_t kMaxArrayElements = int64_t(1) << 25;       // one array (128 MiB of f32)
constexpr int64_t kMaxDim = int64_t(1) << 24;                 // one dimension of an array

// Overflow-safe arithmetic on sizes: throws FormatError("<what>: ... too large")
// when the result leaves [0, limit].
int64_t checkedMul(int64_t a, int64_t b, const std::string& what,
                   int64_t limit = std::numeric_limits<int64_t>::max());
int64_t checkedAdd(int64_t a, int64_t b, const std::string& what,
                   int64_t limit = std::numeric_limits<int64_t>::max());

// What one dimension of an array must be: exactly n, or within [lo, hi].
// `why` says where an exact size comes from ("the support points", ...).
struct Extent {
    int64_t lo = 0, hi = kMaxDim;
    std::string why;
    static Extent exactly(int64_t n, std::string why = {}) { return {n, n, std::move(why)}; }
    static Extent upTo(int64_t hi) { return {0, hi, {}}; }
    static Extent between(int64_t lo, int64_t hi) { return {lo, hi, {}}; }
    static Extent any() { return {0, kMaxDim, {}}; }
};

// The checked fields of one component: names are relative to `prefix`
// ("gp/visual/" + "alpha"), messages use the full name.
class Fields {
public:
    Fields(const Container& c, std::string prefix = {}) : c_(c), prefix_(std::move(prefix)) {}

    const Container& container() const { return c_; }
    const std::string& prefix() const { return prefix_; }
    std::string full(const std::string& name) const { return prefix_ + name; }
    bool hasMeta(const std::string& key) const { return c_.hasMeta(full(key)); }
    bool has(const std::string& name) const { return c_.has(full(name)); }

    // Metadata: a finite number in [lo, hi]; an integer (no fraction) in [lo, hi]; 0 or 1.
    double real(const std::string& key, double lo, double hi) const;
    int64_t integer(const std::string& key, int64_t lo, int64_t hi) const;
    bool flag(const std::string& key) const;
    const std::string& text(const std::string& key) const;

    // Arrays, checked before any allocation: dtype, rank, each dimension
    // against its Extent, the element count against kMaxArrayElements, and
    // every value finite (floats) or within [lo, hi] (ints).
    Eigen::MatrixXf matrix(const std::string& name, const Extent& rows, const Extent& cols) const;
    Eigen::VectorXf vector(const std::string& name, const Extent& n) const;
    // i32 values whose first dimension is within `n` and whose further
    // dimensions are exactly `trailing` (e.g. {3} for triples), flattened.
    std::vector<int32_t> ints(const std::string& name, const Extent& n, std::vector<int64_t> trailing, int64_t lo,
                              int64_t hi) const;
    // The one value of a 1-element i32 array, in [lo, hi].
    int64_t intScalar(const std::string& name, int64_t lo, int64_t hi) const;
    // The raw array with its shape checked (for quantised or byte data).
    const Array& array(const std::string& name, std::vector<Extent> dims) const;

    // A FormatError "'<prefix><name>' <why>".
    [[noreturn]] void fail(const std::string& name, const std::string& why) const;

private:
    const Container& c_;
    std::string prefix_;
};

// Every f32/f64 value of `a` finite; otherwise FormatError naming the array and the first bad element.
void requireFinite(const Array& a, const std::string& name);

// "a x b x c" of a shape, for messages.
std::string shapeText(const std::vector<uint64_t>& shape);

}  // namespace mp::io

#include "mutator.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>

namespace mp::fuzz {
namespace {

template <class Map>
auto pick(Map& m, Rng& rng) {
    auto it = m.begin();
    std::advance(it, long(rng.below(m.size())));
    return it;
}

std::string num(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

// A value being edited as an integer: saturated (NaN as 0), and within 2^61 so
// that the edits below cannot overflow. An earlier edit may have left anything.
int64_t asInteger(double v) { return std::isnan(v) ? 0 : int64_t(std::clamp(v, -0x1p61, 0x1p61)); }

// Boundary integers: the ones that overflow sizes, indices and casts.
int64_t interestingInt(Rng& rng, int64_t current, int64_t count) {
    static const int64_t fixed[] = {0, 1, -1, 2, 3, 7, 255, 256, 65535, 65536, 65999998, 20000,
                                    int64_t(1) << 30, (int64_t(1) << 30) + 1, (int64_t(1) << 31) - 1,
                                    -(int64_t(1) << 31), (int64_t(1) << 31) - 2, 1000000000, 1 << 24};
    switch (rng.below(4)) {
        case 0: return current + int64_t(rng.below(5)) - 2;
        case 1: return rng.below(2) ? current * 2 : -current;
        case 2: return count + int64_t(rng.below(3)) - 1;
        default: return fixed[rng.below(std::size(fixed))];
    }
}

double interestingReal(Rng& rng, double current) {
    static const double fixed[] = {std::nan(""), HUGE_VAL, -HUGE_VAL, 0.0, -0.0, 1.0, -1.0, 1e30, -1e30,
                                   FLT_MAX, -FLT_MAX, FLT_MIN, 1e-45, 1e10, 2147483647.0, 2147483648.0,
                                   1e9, 65999998, 20000, 1e300, -1e300, 1e-300};
    switch (rng.below(3)) {
        case 0: return current * (rng.below(2) ? 1e6 : -1.0);
        case 1: return current + (rng.uniform() - 0.5) * 10.0;
        default: return fixed[rng.below(std::size(fixed))];
    }
}

template <class T>
T load(const io::Array& a, uint64_t i) {
    T v;
    std::memcpy(&v, a.bytes.data() + i * sizeof(T), sizeof(T));
    return v;
}
template <class T>
void store(io::Array& a, uint64_t i, T v) {
    std::memcpy(a.bytes.data() + i * sizeof(T), &v, sizeof(T));
}

// A value of `a` read as a double, and written from one (saturating for ints).
double get(const io::Array& a, uint64_t i) {
    switch (a.dtype) {
        case io::DType::U8: return load<uint8_t>(a, i);
        case io::DType::I8: return load<int8_t>(a, i);
        case io::DType::I16: return load<int16_t>(a, i);
        case io::DType::I32: return load<int32_t>(a, i);
        case io::DType::F32: return load<float>(a, i);
        case io::DType::F64: return load<double>(a, i);
    }
    return 0;
}
template <class T>
T saturate(double v) {
    if (!(v == v)) return 0;
    if (v <= double(std::numeric_limits<T>::min())) return std::numeric_limits<T>::min();
    if (v >= double(std::numeric_limits<T>::max())) return std::numeric_limits<T>::max();
    return T(v);
}
void set(io::Array& a, uint64_t i, double v) {
    switch (a.dtype) {
        case io::DType::U8: store(a, i, saturate<uint8_t>(v)); break;
        case io::DType::I8: store(a, i, saturate<int8_t>(v)); break;
        case io::DType::I16: store(a, i, saturate<int16_t>(v)); break;
        case io::DType::I32: store(a, i, saturate<int32_t>(v)); break;
        case io::DType::F32: store(a, i, float(v)); break;
        case io::DType::F64: store(a, i, v); break;
    }
}
bool isFloat(io::DType t) { return t == io::DType::F32 || t == io::DType::F64; }

std::string elementEdit(io::Container& c, Rng& rng) {
    auto it = pick(c.arrays(), rng);
    io::Array a = it->second;
    const uint64_t n = a.bytes.size() / io::dtypeSize(a.dtype);
    if (n == 0) return it->first + ": empty, left alone";
    const int edits = rng.below(4) == 0 ? 1 + int(rng.below(8)) : 1;
    std::string d;
    for (int k = 0; k < edits; ++k) {
        const uint64_t i = rng.below(3) == 0 ? (rng.below(2) ? 0 : n - 1) : rng.below(n);
        const double v = isFloat(a.dtype) ? interestingReal(rng, get(a, i))
                                          : double(interestingInt(rng, asInteger(get(a, i)), int64_t(n)));
        set(a, i, v);
        d += (k ? ", " : "") + it->first + "[" + std::to_string(i) + "] = " + num(get(a, i));
    }
    c.put(it->first, std::move(a));
    return d;
}

std::string bitFlip(io::Container& c, Rng& rng) {
    auto it = pick(c.arrays(), rng);
    io::Array a = it->second;
    if (a.bytes.empty()) return it->first + ": empty, left alone";
    const int flips = 1 + int(rng.below(rng.below(2) ? 2 : 16));
    for (int k = 0; k < flips; ++k) {
        const uint64_t bit = rng.below(a.bytes.size() * 8);
        a.bytes[bit / 8] ^= uint8_t(1u << (bit % 8));
    }
    const std::string name = it->first;
    c.put(name, std::move(a));
    return name + ": " + std::to_string(flips) + " bit flip(s)";
}

// A dimension changed, the data resized to match (cycling the old bytes), capped.
std::string shapeEdit(io::Container& c, Rng& rng) {
    auto it = pick(c.arrays(), rng);
    io::Array a = it->second;
    const std::string name = it->first;
    const uint64_t count = a.count();
    if (rng.below(4) == 0 || a.shape.empty()) {  // same data, another rank
        switch (rng.below(3)) {
            case 0: a.shape = {count}; break;
            case 1: a.shape = {1, count}; break;
            default: a.shape = {count, 1}; break;
        }
        const std::string d = name + ": reshaped to " + std::to_string(a.shape.size()) + "-D";
        c.put(name, std::move(a));
        return d;
    }
    const size_t k = rng.below(a.shape.size());
    const uint64_t old = a.shape[k];
    uint64_t dim = 0;
    switch (rng.below(6)) {
        case 0: dim = old + 1; break;
        case 1: dim = old ? old - 1 : 1; break;
        case 2: dim = old * 2; break;
        case 3: dim = old / 2; break;
        case 4: dim = rng.below(4); break;
        default: dim = old + 1 + rng.below(8); break;
    }
    a.shape[k] = dim;
    const uint64_t size = a.count() * io::dtypeSize(a.dtype);
    if (size > (uint64_t(16) << 20)) return name + ": shape edit too large, left alone";
    std::vector<uint8_t> bytes(size);
    for (uint64_t i = 0; i < size; ++i) bytes[i] = a.bytes.empty() ? 0 : a.bytes[i % a.bytes.size()];
    a.bytes.swap(bytes);
    const std::string d = name + ": dimension " + std::to_string(k) + " " + std::to_string(old) + " -> " +
                          std::to_string(dim);
    c.put(name, std::move(a));
    return d;
}

std::string dtypeEdit(io::Container& c, Rng& rng) {
    auto it = pick(c.arrays(), rng);
    const io::Array& a = it->second;
    static const io::DType types[] = {io::DType::U8, io::DType::I8, io::DType::I16,
                                      io::DType::I32, io::DType::F32, io::DType::F64};
    io::Array b;
    b.dtype = types[rng.below(std::size(types))];
    b.shape = a.shape;
    const uint64_t n = a.count();
    if (n * io::dtypeSize(b.dtype) > (uint64_t(16) << 20)) return it->first + ": dtype edit too large, left alone";
    b.bytes.resize(n * io::dtypeSize(b.dtype));
    for (uint64_t i = 0; i < n; ++i) set(b, i, get(a, i));
    const std::string d = it->first + ": " + io::dtypeName(a.dtype) + " -> " + io::dtypeName(b.dtype);
    c.put(it->first, std::move(b));
    return d;
}

std::string metaEdit(io::Container& c, Rng& rng) {
    if (c.allMeta().empty()) return "no metadata";
    auto it = pick(c.allMeta(), rng);
    const std::string key = it->first;
    const std::string old = it->second;
    char* end = nullptr;
    const double v = std::strtod(old.c_str(), &end);
    const bool numeric = end != old.c_str() && !*end;
    static const char* junk[] = {"", "nan", "inf", "-inf", "abc", "1e", " 5", "0x10", "1,5", "-0", "1e309",
                                 "2147483648", "-2147483649", "4294967296", "99999999999999999999"};
    std::string value;
    if (numeric && rng.below(3) != 0) {
        value = rng.below(2) ? num(interestingReal(rng, v)) : std::to_string(interestingInt(rng, asInteger(v), 0));
    } else if (rng.below(5) == 0) {
        c.eraseMeta(key);
        return "metadata '" + key + "' removed";
    } else {
        value = junk[rng.below(std::size(junk))];
    }
    c.setMeta(key, value);
    return "metadata '" + key + "' = '" + value + "'";
}

std::string structural(io::Container& c, Rng& rng) {
    auto it = pick(c.arrays(), rng);
    const std::string name = it->first;
    if (rng.below(2)) {
        c.erase(name);
        return name + ": removed";
    }
    const auto other = pick(c.arrays(), rng);
    const std::string from = other->first;
    io::Array copy = other->second;
    c.put(name, std::move(copy));
    return name + ": replaced by a copy of " + from;
}

}  // namespace

std::string mutateOnce(io::Container& c, Rng& rng) {
    if (c.arrays().empty()) return metaEdit(c, rng);
    const uint64_t r = rng.below(100);
    if (r < 35) return elementEdit(c, rng);
    if (r < 50) return bitFlip(c, rng);
    if (r < 65) return shapeEdit(c, rng);
    if (r < 72) return dtypeEdit(c, rng);
    if (r < 94) return metaEdit(c, rng);
    return structural(c, rng);
}

std::string mutate(io::Container& c, Rng& rng) {
    const uint64_t r = rng.below(10);
    const int n = r < 6 ? 1 : r < 9 ? 2 : 3;
    std::string d;
    for (int i = 0; i < n; ++i) d += (i ? "; " : "") + mutateOnce(c, rng);
    return d;
}

}  // namespace mp::fuzz

#include "io/container.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "io/atomic_file.hpp"
#include "io/crc32.hpp"

namespace mp::io {

// Byte layout (all integers little-endian):
//   header (32 bytes): magic "MPCF\r\n\x1a\n" | u32 format version | u32 flags (0)
//                      | u64 payload size | u32 payload CRC-32 | u32 header CRC-32 (of the first 28 bytes)
//   payload: u32 meta count, then (u32 key length, key, u32 value length, value)...
//            u32 array count, then per array: u32 name length, name, u8 dtype, u8 rank,
//            u16 zero, u64 dims[rank], u64 byte count, zero padding to 8, data.
namespace {

constexpr uint8_t kMagic[8] = {'M', 'P', 'C', 'F', '\r', '\n', 0x1a, '\n'};
constexpr size_t kHeaderSize = 32;
constexpr uint32_t kMaxRank = 8;

static_assert(sizeof(float) == 4 && sizeof(double) == 8, "IEEE floats expected");

class Writer {
public:
    void u8(uint8_t v) { buf.push_back(v); }
    void u16(uint16_t v) { raw(&v, 2); }
    void u32(uint32_t v) { raw(&v, 4); }
    void u64(uint64_t v) { raw(&v, 8); }
    void str(const std::string& s) {
        u32(static_cast<uint32_t>(s.size()));
        raw(s.data(), s.size());
    }
    void raw(const void* p, size_t n) {
        const auto* b = static_cast<const uint8_t*>(p);
        buf.insert(buf.end(), b, b + n);
    }
    void padTo8(size_t base) {
        while ((base + buf.size()) % 8) buf.push_back(0);
    }
    std::vector<uint8_t> buf;
};

// Bounds-checked reader: every read names what it was reading when it runs out.
class Reader {
public:
    Reader(const uint8_t* p, size_t n, size_t base) : p_(p), n_(n), base_(base) {}
    void need(size_t k, const char* what) const {
        if (k > n_ - pos_)
            throw FormatError(std::string("file is truncated or corrupt: ran out of data reading ") + what);
    }
    template <class T>
    T num(const char* what) {
        need(sizeof(T), what);
        T v;
        std::memcpy(&v, p_ + pos_, sizeof(T));
        pos_ += sizeof(T);
        return v;
    }
    std::string str(const char* what) {
        uint32_t len = num<uint32_t>(what);
        need(len, what);
        std::string s(reinterpret_cast<const char*>(p_ + pos_), len);
        pos_ += len;
        return s;
    }
    const uint8_t* take(size_t k, const char* what) {
        need(k, what);
        const uint8_t* r = p_ + pos_;
        pos_ += k;
        return r;
    }
    void skipPad8() {
        size_t pad = (8 - (base_ + pos_) % 8) % 8;
        take(pad, "padding");
    }
    bool atEnd() const { return pos_ == n_; }
    uint64_t remaining() const { return n_ - pos_; }

private:
    const uint8_t* p_;
    size_t n_, pos_ = 0, base_;
};

bool validDType(uint8_t t) { return t >= 1 && t <= 6; }

}  // namespace

size_t dtypeSize(DType t) {
    switch (t) {
        case DType::U8:
        case DType::I8: return 1;
        case DType::I16: return 2;
        case DType::I32:
        case DType::F32: return 4;
        case DType::F64: return 8;
    }
    return 0;
}

const char* dtypeName(DType t) {
    switch (t) {
        case DType::U8: return "u8";
        case DType::I8: return "i8";
        case DType::I16: return "i16";
        case DType::I32: return "i32";
        case DType::F32: return "f32";
        case DType::F64: return "f64";
    }
    return "?";
}

uint64_t Array::count() const {
    uint64_t c = 1;
    for (auto d : shape) c *= d;
    return c;
}

Container::Container(const std::string& kind, uint32_t kindVersion) {
    meta_["kind"] = kind;
    meta_["kind_version"] = std::to_string(kindVersion);
}

const std::string& Container::meta(const std::string& key) const {
    auto it = meta_.find(key);
    if (it == meta_.end()) throw FormatError("missing metadata '" + key + "'");
    return it->second;
}

double Container::metaNumber(const std::string& key) const {
    const std::string& v = meta(key);
    char* end = nullptr;
    double d = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end) throw FormatError("metadata '" + key + "' is not a number: '" + v + "'");
    return d;
}

void Container::requireKind(const std::string& kind, uint32_t maxVersion) const {
    auto it = meta_.find("kind");
    const std::string have = it == meta_.end() ? std::string("(none)") : it->second;
    if (have != kind) throw FormatError("this is a '" + have + "' file, expected '" + kind + "'");
    const double v = metaNumber("kind_version");
    if (!(v >= 1) || v != std::floor(v))  // NaN too
        throw FormatError("'" + kind + "' version '" + meta("kind_version") + "' is not a version (a whole number from 1)");
    if (v > maxVersion)
        throw FormatError("'" + kind + "' version " + meta("kind_version") +
                          " is newer than this build reads (up to " + std::to_string(maxVersion) +
                          "): upgrade mouthpiece");
}

void Container::put(const std::string& name, Array a) {
    if (a.bytes.size() != a.count() * dtypeSize(a.dtype))
        throw std::invalid_argument("array '" + name + "': byte count does not match its shape");
    if (a.shape.size() > kMaxRank) throw std::invalid_argument("array '" + name + "': rank too high");
    arrays_[name] = std::move(a);
}

void Container::putMatrix(const std::string& name, const Eigen::Ref<const Eigen::MatrixXf>& m) {
    MatrixRF r = m;
    Array a{DType::F32, {uint64_t(r.rows()), uint64_t(r.cols())}, {}};
    a.bytes.resize(size_t(r.size()) * 4);
    if (r.size()) std::memcpy(a.bytes.data(), r.data(), a.bytes.size());
    put(name, std::move(a));
}

void Container::putVector(const std::string& name, const Eigen::Ref<const Eigen::VectorXf>& v) {
    Array a{DType::F32, {uint64_t(v.size())}, {}};
    a.bytes.resize(size_t(v.size()) * 4);
    for (Eigen::Index i = 0; i < v.size(); ++i) {
        const float x = v[i];
        std::memcpy(a.bytes.data() + 4 * i, &x, 4);
    }
    put(name, std::move(a));
}

void Container::putInts(const std::string& name, const std::vector<int32_t>& v, std::vector<uint64_t> shape) {
    if (shape.empty()) shape = {uint64_t(v.size())};
    Array a{DType::I32, std::move(shape), {}};
    a.bytes.resize(v.size() * 4);
    if (!v.empty()) std::memcpy(a.bytes.data(), v.data(), a.bytes.size());
    put(name, std::move(a));
}

void Container::putBytes(const std::string& name, const std::vector<uint8_t>& v) {
    put(name, Array{DType::U8, {uint64_t(v.size())}, v});
}

const Array& Container::array(const std::string& name) const {
    auto it = arrays_.find(name);
    if (it == arrays_.end()) throw FormatError("missing array '" + name + "'");
    return it->second;
}

namespace {

void copyAsFloat(const Array& a, float* out, const std::string& name) {
    const uint64_t n = a.count();
    if (a.dtype == DType::F32) {
        if (n) std::memcpy(out, a.bytes.data(), n * 4);
    } else if (a.dtype == DType::F64) {
        for (uint64_t i = 0; i < n; ++i) {
            double d;
            std::memcpy(&d, a.bytes.data() + 8 * i, 8);
            out[i] = static_cast<float>(d);
        }
    } else {
        throw FormatError("array '" + name + "' has dtype " + dtypeName(a.dtype) + ", expected f32 or f64");
    }
}

}  // namespace

Eigen::MatrixXf Container::matrix(const std::string& name) const {
    const Array& a = array(name);
    if (a.shape.size() != 2) throw FormatError("array '" + name + "' is not 2-D");
    MatrixRF r(Eigen::Index(a.shape[0]), Eigen::Index(a.shape[1]));
    copyAsFloat(a, r.data(), name);
    return r;
}

Eigen::VectorXf Container::vector(const std::string& name) const {
    const Array& a = array(name);
    if (a.shape.size() != 1) throw FormatError("array '" + name + "' is not 1-D");
    Eigen::VectorXf v(Eigen::Index(a.shape[0]));
    copyAsFloat(a, v.data(), name);
    return v;
}

std::vector<int32_t> Container::ints(const std::string& name) const {
    const Array& a = array(name);
    if (a.dtype != DType::I32) throw FormatError("array '" + name + "' is not i32");
    std::vector<int32_t> v(a.count());
    if (!v.empty()) std::memcpy(v.data(), a.bytes.data(), v.size() * 4);
    return v;
}

const std::vector<uint8_t>& Container::bytes(const std::string& name) const {
    const Array& a = array(name);
    if (a.dtype != DType::U8 && a.dtype != DType::I8) throw FormatError("array '" + name + "' is not bytes");
    return a.bytes;
}

std::vector<uint8_t> Container::serialize() const {
    Writer w;
    w.u32(static_cast<uint32_t>(meta_.size()));
    for (const auto& [k, v] : meta_) {
        w.str(k);
        w.str(v);
    }
    w.u32(static_cast<uint32_t>(arrays_.size()));
    for (const auto& [name, a] : arrays_) {
        w.str(name);
        w.u8(static_cast<uint8_t>(a.dtype));
        w.u8(static_cast<uint8_t>(a.shape.size()));
        w.u16(0);
        for (auto d : a.shape) w.u64(d);
        w.u64(a.bytes.size());
        w.padTo8(kHeaderSize);
        w.raw(a.bytes.data(), a.bytes.size());
    }
    Writer h;
    h.raw(kMagic, 8);
    h.u32(kFormatVersion);
    h.u32(0);
    h.u64(w.buf.size());
    h.u32(crc32(w.buf.data(), w.buf.size()));
    h.u32(crc32(h.buf.data(), h.buf.size()));
    h.raw(w.buf.data(), w.buf.size());
    return std::move(h.buf);
}

Container Container::parse(const uint8_t* data, size_t size) {
    if (size < 8 || std::memcmp(data, kMagic, 8) != 0) {
        if (size < 8 && size > 0 && std::memcmp(data, kMagic, size) == 0)
            throw FormatError("file is truncated: shorter than its header");
        throw FormatError("not a mouthpiece file (wrong magic bytes)");
    }
    if (size < kHeaderSize) throw FormatError("file is truncated: shorter than its header");
    Reader hr(data, kHeaderSize, 0);
    hr.take(8, "magic");
    const auto version = hr.num<uint32_t>("version");
    const auto flags = hr.num<uint32_t>("flags");
    const auto payloadSize = hr.num<uint64_t>("payload size");
    const auto payloadCrc = hr.num<uint32_t>("payload checksum");
    const auto headerCrc = hr.num<uint32_t>("header checksum");
    if (crc32(data, 28) != headerCrc) throw FormatError("file header is corrupt (checksum mismatch)");
    if (version > kFormatVersion)
        throw FormatError("file format version " + std::to_string(version) + " is newer than this build reads (" +
                          std::to_string(kFormatVersion) + "): upgrade mouthpiece");
    if (version == 0 || flags != 0) throw FormatError("file header is corrupt (bad version or flags)");
    if (payloadSize > size - kHeaderSize)
        throw FormatError("file is truncated: " + std::to_string(size - kHeaderSize) + " of " +
                          std::to_string(payloadSize) + " payload bytes present");
    if (payloadSize < size - kHeaderSize) throw FormatError("file has trailing bytes after its payload");
    const uint8_t* payload = data + kHeaderSize;
    if (crc32(payload, payloadSize) != payloadCrc) throw FormatError("file is corrupt (payload checksum mismatch)");

    Container c;
    Reader r(payload, payloadSize, kHeaderSize);
    const auto nMeta = r.num<uint32_t>("metadata count");
    for (uint32_t i = 0; i < nMeta; ++i) {
        std::string k = r.str("metadata key");
        c.meta_[k] = r.str("metadata value");
    }
    const auto nArrays = r.num<uint32_t>("array count");
    for (uint32_t i = 0; i < nArrays; ++i) {
        std::string name = r.str("array name");
        const auto dt = r.num<uint8_t>("array dtype");
        const auto rank = r.num<uint8_t>("array rank");
        r.num<uint16_t>("array header");
        if (!validDType(dt)) throw FormatError("array '" + name + "' has an unknown dtype");
        if (rank > kMaxRank) throw FormatError("array '" + name + "' has an implausible rank");
        Array a;
        a.dtype = static_cast<DType>(dt);
        uint64_t count = 1;
        for (uint8_t d = 0; d < rank; ++d) {
            const auto dim = r.num<uint64_t>("array shape");
            if (dim != 0 && count > std::numeric_limits<uint64_t>::max() / 8 / dim)
                throw FormatError("array '" + name + "' has an implausible shape");
            count *= dim;
            a.shape.push_back(dim);
        }
        const auto nbytes = r.num<uint64_t>("array size");
        if (nbytes != count * dtypeSize(a.dtype))
            throw FormatError("array '" + name + "': byte count does not match its shape");
        r.skipPad8();
        // Compared as 64-bit before any narrowing to size_t (32 bits in WASM).
        if (nbytes > r.remaining())
            throw FormatError("file is truncated or corrupt: array '" + name + "' claims " + std::to_string(nbytes) +
                              " bytes, " + std::to_string(r.remaining()) + " remain");
        const uint8_t* p = r.take(size_t(nbytes), "array data");
        a.bytes.assign(p, p + nbytes);
        c.arrays_[name] = std::move(a);
    }
    if (!r.atEnd()) throw FormatError("file is corrupt: unexpected bytes after the last array");
    return c;
}

void Container::save(const std::string& path) const {
    const auto bytes = serialize();
    writeFileAtomic(path, bytes.data(), bytes.size());
}

std::vector<uint8_t> readContainerFile(const std::string& path, uint64_t maxBytes) {
    // The header first: a file that is not a container (or /dev/zero) is
    // refused before more than 32 bytes are read, and the payload size it
    // declares is checked against the limit before anything is allocated.
    std::vector<uint8_t> bytes = readFilePrefix(path, kHeaderSize);
    const auto fail = [&](const std::string& why) { return FormatError(path + ": " + why); };
    if (bytes.size() >= 8 && std::memcmp(bytes.data(), kMagic, 8) != 0)
        throw fail("not a mouthpiece file (wrong magic bytes)");
    if (bytes.size() == kHeaderSize && crc32(bytes.data(), 28) == [&] {
            uint32_t v;
            std::memcpy(&v, bytes.data() + 28, 4);
            return v;
        }()) {
        uint64_t payload;
        std::memcpy(&payload, bytes.data() + 16, 8);
        if (maxBytes < kHeaderSize || payload > maxBytes - kHeaderSize)
            throw fail("its header declares " + std::to_string(payload) + " payload bytes, more than the " +
                       std::to_string(maxBytes >> 20) + " MiB a loader reads");
    }
    return readFile(path, maxBytes);
}

Container Container::load(const std::string& path) {
    const auto bytes = readContainerFile(path);
    try {
        return parse(bytes.data(), bytes.size());
    } catch (const FormatError& e) {
        throw FormatError(path + ": " + e.what());
    }
}

}  // namespace mp::io

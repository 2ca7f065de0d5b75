// Network::save and Network::load: the network as named arrays of a container.
// Model files come from strangers, so load checks every field against the
// spec, and the spec against nn::limits, before it allocates anything.
#include <cmath>
#include <cstring>
#include <limits>

#include "io/container.hpp"
#include "nn/network.hpp"

namespace mp::nn {
namespace {

constexpr int kLayerFields = 6;  // kind, in, out, kernel, dilation, body rows
constexpr float kHalfMax = 65504.f;

// IEEE 754 binary16, round to nearest even; |v| <= kHalfMax.
uint16_t toHalf(float v) {
    uint32_t x;
    std::memcpy(&x, &v, 4);
    const uint16_t sign = uint16_t((x >> 16) & 0x8000);
    uint32_t mant = x & 0x7fffff;
    const int e = int((x >> 23) & 0xff) - 127 + 15;
    if (e <= 0) {  // half subnormal (or zero): mant * 2^-24
        if (e < -10) return sign;
        mant |= 0x800000;
        const int shift = 14 - e;
        uint32_t h = mant >> shift;
        const uint32_t rem = mant & ((1u << shift) - 1), halfway = 1u << (shift - 1);
        if (rem > halfway || (rem == halfway && (h & 1))) ++h;
        return uint16_t(sign | h);
    }
    uint32_t h = (uint32_t(e) << 10) | (mant >> 13);
    const uint32_t rem = mant & 0x1fff;
    if (rem > 0x1000 || (rem == 0x1000 && (h & 1))) ++h;  // a carry into the exponent is right
    return uint16_t(sign | h);
}

float fromHalf(uint16_t h) {
    const int exp = (h >> 10) & 0x1f;
    const uint32_t mant = h & 0x3ff;
    const float sign = (h & 0x8000) ? -1.f : 1.f;
    if (exp == 0) return sign * std::ldexp(float(mant), -24);
    if (exp == 31) return mant ? std::numeric_limits<float>::quiet_NaN() : sign * std::numeric_limits<float>::infinity();
    return sign * std::ldexp(float(mant | 0x400), exp - 25);
}

void flatten(const std::vector<Layer>& layers, std::vector<int32_t>& rows) {
    for (const Layer& l : layers) {
        const size_t at = rows.size();
        rows.insert(rows.end(), {int32_t(l.kind), l.in, l.out, l.kernel, l.dilation, 0});
        flatten(l.body, rows);
        rows[at + 5] = int32_t((rows.size() - at) / kLayerFields - 1);
    }
}

struct Reader {
    const io::Container& c;
    std::string prefix;

    [[noreturn]] void fail(const std::string& what) const {
        throw io::FormatError("network '" + prefix + "': " + what);
    }

    int metaInt(const std::string& key, int lo, int hi) const {
        const double v = c.metaNumber(prefix + key);
        if (!(v >= lo && v <= hi) || v != std::floor(v))
            fail(key + " is " + c.meta(prefix + key) + ", must be an integer in [" + std::to_string(lo) + ", " +
                 std::to_string(hi) + "]");
        return int(v);
    }

    // Rows [begin, end) of the layer table as a list of layers.
    std::vector<Layer> layers(const std::vector<int32_t>& t, long begin, long end, int depth) const {
        if (depth > limits::kMaxDepth) fail("layers: residual layers nest too deep");
        std::vector<Layer> out;
        for (long r = begin; r < end;) {
            const int32_t* f = &t[size_t(r) * kLayerFields];
            const long bodyRows = f[5];
            const std::string row = "layers row " + std::to_string(r);
            if (bodyRows < 0 || bodyRows > end - r - 1)
                fail(row + ": its body of " + std::to_string(bodyRows) + " rows runs past its parent");
            Layer l;
            l.kind = LayerKind(f[0]);
            l.in = f[1], l.out = f[2], l.kernel = f[3], l.dilation = f[4];
            if (l.kind == LayerKind::Residual)
                l.body = layers(t, r + 1, r + 1 + bodyRows, depth + 1);
            else if (bodyRows != 0)
                fail(row + ": only a residual layer has a body");
            out.push_back(std::move(l));
            r += 1 + bodyRows;
        }
        return out;
    }

    const io::Array& shaped(const std::string& name, io::DType dtype, const std::vector<uint64_t>& shape) const {
        if (!c.has(prefix + name)) fail("array " + name + " is missing");
        const io::Array& a = c.array(prefix + name);
        if (a.dtype != dtype)
            fail(name + " is " + io::dtypeName(a.dtype) + ", expected " + io::dtypeName(dtype));
        if (a.shape != shape) {
            std::string want;
            for (uint64_t d : shape) want += (want.empty() ? "" : " x ") + std::to_string(d);
            fail(name + " has the wrong shape for its layer (expected " + want + ")");
        }
        return a;
    }
};

}  // namespace

void Network::save(io::Container& c, const std::string& prefix, WeightFormat format) const {
    const bool half = format == WeightFormat::F16;
    c.setMeta(prefix + "nn_version", std::to_string(kVersion));
    c.setMeta(prefix + "inputs", std::to_string(inputs()));
    c.setMeta(prefix + "future", std::to_string(future()));
    c.setMeta(prefix + "weights", half ? "f16" : "f32");
    std::vector<int32_t> rows;
    flatten(spec_.layers, rows);
    c.putInts(prefix + "layers", rows, {uint64_t(rows.size() / kLayerFields), uint64_t(kLayerFields)});
    for (int i = 0; i < convCount(); ++i) {
        const Layer& l = convLayers_[size_t(i)];
        const Eigen::MatrixXf& w = convs_[size_t(i)].weights;
        const std::string name = prefix + "conv" + std::to_string(i);
        if (!w.allFinite() || !convs_[size_t(i)].bias.allFinite())
            throw std::invalid_argument("nn save: conv " + std::to_string(i) + " has a non-finite weight");
        if (half && w.cwiseAbs().maxCoeff() > kHalfMax)
            throw std::invalid_argument("nn save: conv " + std::to_string(i) + " has a weight beyond f16's range");
        // PyTorch's layout [out, in, kernel].
        io::Array a{half ? io::DType::I16 : io::DType::F32,
                    {uint64_t(l.out), uint64_t(l.in), uint64_t(l.kernel)},
                    std::vector<uint8_t>(size_t(w.size()) * (half ? 2 : 4))};
        size_t k = 0;
        for (int o = 0; o < l.out; ++o)
            for (int ch = 0; ch < l.in; ++ch)
                for (int j = 0; j < l.kernel; ++j, ++k) {
                    const float v = w(o, j * l.in + ch);
                    if (half) {
                        const uint16_t h = toHalf(v);
                        std::memcpy(&a.bytes[2 * k], &h, 2);
                    } else {
                        std::memcpy(&a.bytes[4 * k], &v, 4);
                    }
                }
        c.put(name + "/w", std::move(a));
        c.putVector(name + "/b", convs_[size_t(i)].bias);
    }
}

Network Network::load(const io::Container& c, const std::string& prefix) {
    const Reader rd{c, prefix};
    if (!c.hasMeta(prefix + "nn_version")) throw io::FormatError("no network under '" + prefix + "' in this file");
    const int version = rd.metaInt("nn_version", 1, std::numeric_limits<int>::max());
    if (version > kVersion)
        rd.fail("version " + std::to_string(version) + " is newer than this build reads (" +
                std::to_string(kVersion) + ")");
    Spec spec;
    spec.inputs = rd.metaInt("inputs", 1, limits::kMaxWidth);
    spec.future = rd.metaInt("future", 0, limits::kMaxFuture);
    const std::string format = c.meta(prefix + "weights");
    if (format != "f32" && format != "f16") rd.fail("weights is '" + format + "', expected f32 or f16");
    const bool half = format == "f16";

    if (!c.has(prefix + "layers")) rd.fail("array layers is missing");
    const io::Array& table = c.array(prefix + "layers");
    if (table.dtype != io::DType::I32 || table.shape.size() != 2 || table.shape[1] != kLayerFields ||
        table.shape[0] < 1 || table.shape[0] > uint64_t(limits::kMaxLayers))
        rd.fail("layers must be i32 [L, " + std::to_string(kLayerFields) + "] with 1 <= L <= " +
                std::to_string(limits::kMaxLayers));
    const std::vector<int32_t> t = c.ints(prefix + "layers");
    spec.layers = rd.layers(t, 0, long(table.shape[0]), 0);
    Network net;
    try {
        net = Network(std::move(spec));
    } catch (const std::invalid_argument& e) {
        rd.fail(e.what());
    }

    for (int i = 0; i < net.convCount(); ++i) {
        const Layer& l = net.convLayers_[size_t(i)];
        const std::string name = "conv" + std::to_string(i);
        const io::Array& a = rd.shaped(name + "/w", half ? io::DType::I16 : io::DType::F32,
                                       {uint64_t(l.out), uint64_t(l.in), uint64_t(l.kernel)});
        const io::Array& b = rd.shaped(name + "/b", io::DType::F32, {uint64_t(l.out)});
        Eigen::MatrixXf& w = net.convs_[size_t(i)].weights;
        size_t k = 0;
        for (int o = 0; o < l.out; ++o)
            for (int ch = 0; ch < l.in; ++ch)
                for (int j = 0; j < l.kernel; ++j, ++k) {
                    float v;
                    if (half) {
                        uint16_t h;
                        std::memcpy(&h, &a.bytes[2 * k], 2);
                        v = fromHalf(h);
                    } else {
                        std::memcpy(&v, &a.bytes[4 * k], 4);
                    }
                    w(o, j * l.in + ch) = v;
                }
        Eigen::VectorXf& bias = net.convs_[size_t(i)].bias;
        std::memcpy(bias.data(), b.bytes.data(), b.bytes.size());
        if (!w.allFinite()) rd.fail(name + "/w has a NaN or infinite weight");
        if (!bias.allFinite()) rd.fail(name + "/b has a NaN or infinite bias");
    }
    return net;
}

}  // namespace mp::nn

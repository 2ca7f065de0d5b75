// Network::save and Network::load: the network as named arrays of a container.
// Model files come from strangers, so load checks every field against the
// spec, and the spec against nn::limits, before it allocates anything.
#include <cmath>
#include <cstring>
#include <limits>

#include "io/checked.hpp"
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

// Rows [begin, end) of the layer table as a list of layers.
std::vector<Layer> layersOf(const io::Fields& f, const std::vector<int32_t>& t, long begin, long end, int depth) {
    if (depth > limits::kMaxDepth) f.fail("layers", "nest residual layers too deep");
    std::vector<Layer> out;
    for (long r = begin; r < end;) {
        const int32_t* row = &t[size_t(r) * kLayerFields];
        const long bodyRows = row[5];
        const std::string which = "row " + std::to_string(r);
        if (bodyRows < 0 || bodyRows > end - r - 1)
            f.fail("layers", which + ": its body of " + std::to_string(bodyRows) + " rows runs past its parent");
        Layer l;
        l.kind = LayerKind(row[0]);
        l.in = row[1], l.out = row[2], l.kernel = row[3], l.dilation = row[4];
        if (l.kind == LayerKind::Residual)
            l.body = layersOf(f, t, r + 1, r + 1 + bodyRows, depth + 1);
        else if (bodyRows != 0)
            f.fail("layers", which + ": only a residual layer has a body");
        out.push_back(std::move(l));
        r += 1 + bodyRows;
    }
    return out;
}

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
    const io::Fields f(c, prefix);
    if (!f.hasMeta("nn_version")) throw io::FormatError("no network under '" + prefix + "' in this file");
    const int64_t version = f.integer("nn_version", 1, std::numeric_limits<int32_t>::max());
    if (version > kVersion)
        f.fail("nn_version", "is " + std::to_string(version) + ", newer than this build reads (" +
                                 std::to_string(kVersion) + ")");
    Spec spec;
    spec.inputs = int(f.integer("inputs", 1, limits::kMaxWidth));
    spec.future = int(f.integer("future", 0, limits::kMaxFuture));
    const std::string& format = f.text("weights");
    if (format != "f32" && format != "f16") f.fail("weights", "is '" + format + "', expected f32 or f16");
    const bool half = format == "f16";

    const std::vector<int32_t> t =
        f.ints("layers", io::Extent::between(1, limits::kMaxLayers), {kLayerFields},
               std::numeric_limits<int32_t>::min(), std::numeric_limits<int32_t>::max());
    spec.layers = layersOf(f, t, 0, long(t.size() / kLayerFields), 0);
    Network net;
    try {
        net = Network(std::move(spec));
    } catch (const std::invalid_argument& e) {
        f.fail("layers", e.what());
    }

    for (int i = 0; i < net.convCount(); ++i) {
        const Layer& l = net.convLayers_[size_t(i)];
        const std::string name = "conv" + std::to_string(i);
        using io::Extent;
        const io::Array& a = f.array(name + "/w", {Extent::exactly(l.out, "the layer's outputs"),
                                                   Extent::exactly(l.in, "the layer's inputs"),
                                                   Extent::exactly(l.kernel, "the layer's kernel")});
        const io::DType want = half ? io::DType::I16 : io::DType::F32;
        if (a.dtype != want)
            f.fail(name + "/w", std::string("has dtype ") + io::dtypeName(a.dtype) + ", expected " + io::dtypeName(want));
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
        if (!w.allFinite()) f.fail(name + "/w", "has a NaN or infinite weight");
        net.convs_[size_t(i)].bias = f.vector(name + "/b", Extent::exactly(l.out, "the layer's outputs"));
    }
    return net;
}

}  // namespace mp::nn

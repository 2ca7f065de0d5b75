#include "aam/model.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "aam/quantise.hpp"
#include "io/checked.hpp"

namespace mp::aam {

Photometric normalisePhotometric(float* texture, const float* reference, int pixels) {
    Photometric p;
    for (int c = 0; c < 3; ++c) {
        double sr = 0, st = 0, srr = 0, srt = 0;
        for (int i = 0; i < pixels; ++i) {
            const double r = reference[3 * i + c], t = texture[3 * i + c];
            sr += r, st += t, srr += r * r, srt += r * t;
        }
        const double n = pixels, varR = srr - sr * sr / n, cov = srt - sr * st / n;
        // A flat reference has no contrast to match: then only the offset is estimated.
        const double gain = varR > 1e-9 ? cov / varR : 1.0;
        p.gain[c] = float(std::abs(gain) > 1e-3 ? gain : 1.0);
        p.offset[c] = float((st - p.gain[c] * sr) / n);
        for (int i = 0; i < pixels; ++i) texture[3 * i + c] = (texture[3 * i + c] - p.offset[c]) / p.gain[c];
    }
    return p;
}

void applyPhotometric(const Photometric& p, float* texture, int pixels) {
    for (int i = 0; i < pixels; ++i)
        for (int c = 0; c < 3; ++c) texture[3 * i + c] = p.gain[c] * texture[3 * i + c] + p.offset[c];
}

AamModel::AamModel(Parts parts) : p_(std::move(parts)) {
    const Eigen::Index n = p_.meanShape.size(), d = p_.meanTexture.size(), k = p_.shapeBasis.cols();
    if (n == 0 || p_.shapeBasis.rows() != n || p_.textureBasis.rows() != d || p_.textureBasis.cols() != k ||
        d != p_.warp.textureSize() || p_.paramVariance.size() != k || p_.frameWidth <= 0 || p_.frameHeight <= 0)
        throw std::invalid_argument("AamModel: inconsistent parts (shape " + std::to_string(n) + "x" +
                                    std::to_string(p_.shapeBasis.cols()) + ", texture " + std::to_string(d) + "x" +
                                    std::to_string(p_.textureBasis.cols()) + ", warp texture " +
                                    std::to_string(p_.warp.textureSize()) + ")");
    if (p_.interior && n != 2 * 68) throw std::invalid_argument("AamModel: a mouth interior needs dlib's 68 points");
}

void AamModel::requireParams(Eigen::Index n, const char* what) const {
    if (n != paramCount())
        throw std::invalid_argument(std::string(what) + ": got " + std::to_string(n) + " parameters, the model has " +
                                    std::to_string(paramCount()));
}

Eigen::VectorXf AamModel::shapeFromParams(const Eigen::VectorXf& c) const {
    requireParams(c.size(), "shapeFromParams");
    Eigen::VectorXf s(p_.meanShape.size());
    shapeFromParams(c.data(), s.data());
    return s;
}

void AamModel::shapeFromParams(const float* c, float* out) const {
    Eigen::Map<Eigen::VectorXf> s(out, p_.meanShape.size());
    s.noalias() = p_.meanShape + p_.shapeBasis * Eigen::Map<const Eigen::VectorXf>(c, paramCount());
}

Eigen::VectorXf AamModel::textureFromParams(const Eigen::VectorXf& c) const {
    requireParams(c.size(), "textureFromParams");
    Eigen::VectorXf t(p_.meanTexture.size());
    textureFromParams(c.data(), t.data());
    return t;
}

void AamModel::textureFromParams(const float* c, float* out) const {
    Eigen::Map<Eigen::VectorXf> t(out, p_.meanTexture.size());
    t.noalias() = p_.meanTexture + p_.textureBasis * Eigen::Map<const Eigen::VectorXf>(c, paramCount());
}

Shape AamModel::framedShape(const FrameParams& f) const { return f.pose.apply(shapeFromParams(f.params)); }

Eigen::VectorXf AamModel::paramsFrom(const Shape& referenceShape, const Eigen::VectorXf& normalisedTexture) const {
    // c = Pc^T [Ws bs; bt] with bs = Ps^T dx, bt = Pt^T dg; in terms of the stored
    // bases (shapeBasis = Ps Pcs / Ws, textureBasis = Pt Pct) that is:
    return p_.shapeWeight * p_.shapeWeight * (p_.shapeBasis.transpose() * (referenceShape - p_.meanShape)) +
           p_.textureBasis.transpose() * (normalisedTexture - p_.meanTexture);
}

FrameParams AamModel::project(const Shape& landmarks, const Image& frame) const {
    requireSize(frame, p_.frameWidth, p_.frameHeight, "AamModel::project: the frame");
    if (landmarks.size() != p_.meanShape.size())
        throw std::invalid_argument("AamModel::project: " + std::to_string(landmarks.size() / 2) +
                                    " landmarks given, the model has " + std::to_string(pointCount()));
    if (!landmarks.allFinite()) throw std::invalid_argument("AamModel::project: landmarks are not finite");
    FrameParams f;
    f.pose = alignSimilarity(p_.meanShape, landmarks);
    Eigen::VectorXf texture(p_.meanTexture.size());
    p_.warp.sample(frame, landmarks, texture.data());
    f.light = normalisePhotometric(texture.data(), p_.meanTexture.data(), p_.warp.pixelCount());
    f.params = paramsFrom(f.pose.inverse().apply(landmarks), texture);
    return f;
}

void AamModel::renderOver(const FrameParams& f, Image& target, std::vector<uint8_t>* coverage, bool feather) const {
    requireSize(target, p_.frameWidth, p_.frameHeight, "AamModel::renderOver: the target image");
    Eigen::VectorXf texture = textureFromParams(f.params);
    applyPhotometric(f.light, texture.data(), p_.warp.pixelCount());
    const Shape shape = framedShape(f);
    p_.warp.render(texture.data(), shape, target, coverage, feather);
    if (p_.interior) p_.interior->renderOver(shape, f.light, target);
}

Image AamModel::render(const Eigen::VectorXf& c) const {
    Image out = p_.background;
    renderOver(FrameParams{c, Similarity{}, Photometric{}}, out, nullptr, /*feather=*/true);
    return out;
}

// ---- persistence ----

namespace {

std::vector<int32_t> flatten(const std::vector<Triangle>& tris) {
    std::vector<int32_t> v;
    for (const auto& t : tris) v.insert(v.end(), t.begin(), t.end());
    return v;
}

Eigen::VectorXf toVector(const Similarity& s) { return Eigen::Vector4f(s.a, s.b, s.tx, s.ty); }

}  // namespace

void AamModel::save(io::Container& c, const std::string& prefix) const {
    const auto meta = [&](const std::string& k, double v) { c.setMeta(prefix + k, std::to_string(v)); };
    meta("version", kVersion);
    meta("frame_width", p_.frameWidth);
    meta("frame_height", p_.frameHeight);
    meta("texture_width", p_.warp.width());
    meta("texture_height", p_.warp.height());
    meta("shape_weight", p_.shapeWeight);
    meta("shape_modes", p_.stats.shapeModes);
    meta("texture_modes", p_.stats.textureModes);
    meta("shape_variance_kept", p_.stats.shapeVariance);
    meta("texture_variance_kept", p_.stats.textureVariance);
    meta("combined_variance_kept", p_.stats.combinedVariance);
    meta("training_shapes", p_.stats.trainingShapes);
    meta("training_textures", p_.stats.trainingTextures);
    c.setMeta(prefix + "texture_layout", "RGB interleaved over texture_pixels (y*texture_width+x), 0..255");
    c.putVector(prefix + "reference_pose", toVector(p_.referencePose));
    c.putVector(prefix + "mean_shape", p_.meanShape);
    c.putMatrix(prefix + "shape_basis", p_.shapeBasis);
    c.putInts(prefix + "triangles", flatten(p_.triangles), {uint64_t(p_.triangles.size()), 3});
    c.putVector(prefix + "texture_frame_shape", p_.warp.frameShape());
    c.putInts(prefix + "texture_pixels", p_.warp.pixels());
    c.putVector(prefix + "mean_texture", p_.meanTexture);
    // Mode-major so each basis texture is contiguous (one GPU texture per mode).
    const Quantised q = quantiseColumns(p_.textureBasis, p_.basisBits);
    c.put(prefix + "texture_basis", q.array);
    c.putVector(prefix + "texture_basis_scale", q.scales);
    c.putVector(prefix + "param_variance", p_.paramVariance);
    c.putBytes(prefix + "background_png", encodePng(p_.background));
    if (p_.interior) p_.interior->save(c, prefix + "interior/");
}

AamModel AamModel::load(const io::Container& c, const std::string& prefix) {
    const io::Fields f(c, prefix);
    if (!f.hasMeta("version")) throw io::FormatError("no AAM under '" + prefix + "' in this file");
    if (f.real("version", 0, 1e9) > kVersion)
        throw io::FormatError("the AAM under '" + prefix + "' is version " + f.text("version") +
                              ", newer than this build reads (" + std::to_string(kVersion) + ")");
    using io::Extent;
    Parts p;
    p.frameWidth = int(f.integer("frame_width", 1, kMaxFrameSide));
    p.frameHeight = int(f.integer("frame_height", 1, kMaxFrameSide));
    p.shapeWeight = float(f.real("shape_weight", 1e-12, 1e12));
    p.stats.shapeModes = int(f.integer("shape_modes", 0, kMaxParams));
    p.stats.textureModes = int(f.integer("texture_modes", 0, kMaxParams));
    p.stats.shapeVariance = f.real("shape_variance_kept", 0, 1);
    p.stats.textureVariance = f.real("texture_variance_kept", 0, 1);
    p.stats.combinedVariance = f.real("combined_variance_kept", 0, 1);
    p.stats.trainingShapes = int(f.integer("training_shapes", 0, 1000000000));
    p.stats.trainingTextures = int(f.integer("training_textures", 0, 1000000000));
    const int textureWidth = int(f.integer("texture_width", 1, kMaxTextureSide));
    const int textureHeight = int(f.integer("texture_height", 1, kMaxTextureSide));
    const int64_t raster = io::checkedMul(textureWidth, textureHeight, "'" + f.full("texture_width") + "' x '" +
                                                                           f.full("texture_height") + "'",
                                          kMaxTexturePixels);

    const Eigen::VectorXf pose = f.vector("reference_pose", Extent::exactly(4, "a, b, tx, ty"));
    p.referencePose = {pose[0], pose[1], pose[2], pose[3]};
    p.meanShape = f.vector("mean_shape", Extent::between(6, 2 * kMaxPoints));
    const int64_t coords = p.meanShape.size();
    if (coords % 2) f.fail("mean_shape", "has " + std::to_string(coords) + " values: expected x, y pairs");
    const int points = int(coords / 2);
    p.shapeBasis = f.matrix("shape_basis", Extent::exactly(coords, "the length of 'mean_shape'"),
                            Extent::between(1, kMaxParams));
    const int64_t P = p.shapeBasis.cols();
    // The mesh, the raster and the texture, each checked against the others.
    const std::vector<int32_t> tri = f.ints("triangles", Extent::between(1, kMaxTriangles), {3}, 0, points - 1);
    for (size_t i = 0; i < tri.size(); i += 3) p.triangles.push_back({tri[i], tri[i + 1], tri[i + 2]});
    const Eigen::VectorXf frameShape =
        f.vector("texture_frame_shape", Extent::exactly(coords, "the length of 'mean_shape'"));
    io::checkedMul(raster, P, "the texture raster x the parameters (the renderer's basis textures)",
                   kMaxTexturePixels * 16);
    try {
        p.warp = PiecewiseAffineWarp(frameShape, p.triangles, textureWidth, textureHeight);
    } catch (const std::invalid_argument& e) {
        throw io::FormatError(std::string("bad AAM texture frame: ") + e.what());
    }
    const int64_t pixels = p.warp.pixelCount();
    if (f.ints("texture_pixels", Extent::exactly(pixels, "the pixels the mesh covers"), {}, 0, raster - 1) !=
        p.warp.pixels())
        f.fail("texture_pixels", "does not match the texture frame it was saved with");
    const int64_t textureSize = 3 * pixels;
    p.meanTexture = f.vector("mean_texture", Extent::exactly(textureSize, "3 x the texture pixels"));
    const io::Array& basis =
        f.array("texture_basis", {Extent::exactly(P, "the parameters"), Extent::exactly(textureSize, "3 x the texture pixels")});
    const Eigen::VectorXf scales = f.vector("texture_basis_scale", Extent::exactly(P, "the parameters"));
    // The basis is its integers times these: a larger scale overflows a float
    // on the way to a pixel (the renderer then draws Inf). The saver writes peak / 127 > 0.
    constexpr float kMaxBasisScale = 1e6f;
    for (Eigen::Index i = 0; i < P; ++i)
        if (!(scales[i] > 0 && scales[i] <= kMaxBasisScale)) {
            char value[32];
            std::snprintf(value, sizeof value, "%.9g", double(scales[i]));
            f.fail("texture_basis_scale", "element " + std::to_string(i) + " is " + value + ", outside (0, 1e6]");
        }
    p.textureBasis = dequantiseColumns(basis, scales, f.full("texture_basis"));
    p.basisBits = basis.dtype == io::DType::I8 ? 8 : 16;
    p.paramVariance = f.vector("param_variance", Extent::exactly(P, "the parameters"));
    if ((p.paramVariance.array() < 0).any()) f.fail("param_variance", "has a negative variance");
    const io::Array& png = f.array("background_png", {Extent::between(1, int64_t(io::kMaxContainerBytes))});
    if (png.dtype != io::DType::U8) f.fail("background_png", "is not u8 bytes");
    // The image's size from its header, before it is decoded.
    int bw = 0, bh = 0;
    if (!imageSize(png.bytes.data(), png.bytes.size(), bw, bh)) f.fail("background_png", "is not an image");
    if (bw != p.frameWidth || bh != p.frameHeight)
        f.fail("background_png", "is " + std::to_string(bw) + "x" + std::to_string(bh) + ", the frame is " +
                                     std::to_string(p.frameWidth) + "x" + std::to_string(p.frameHeight));
    try {
        p.background = decodeImage(png.bytes.data(), png.bytes.size());
    } catch (const std::runtime_error& e) {
        f.fail("background_png", e.what());
    }
    if (f.hasMeta("interior/width")) {
        if (points != 68)
            f.fail("interior/width", "is there, but the interior needs dlib's 68 points, not " + std::to_string(points));
        p.interior = MouthInterior::load(io::Fields(c, prefix + "interior/"));
    }
    try {
        return AamModel(std::move(p));
    } catch (const std::invalid_argument& e) {
        throw io::FormatError(std::string("bad AAM: ") + e.what());
    }
}

void AamModel::save(const std::string& path) const {
    io::Container c(kKind, kVersion);
    save(c);
    c.save(path);
}

AamModel AamModel::load(const std::string& path) { return load(io::Container::load(path)); }

}  // namespace mp::aam

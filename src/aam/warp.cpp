#include "aam/warp.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mp::aam {

namespace {

constexpr float kInsideSlack = 1e-4f;

// Barycentric coordinates of (x, y) in triangle t of `s`; false for a degenerate triangle.
bool barycentric(const Shape& s, const Triangle& t, float x, float y, float l[3]) {
    const float x0 = s[2 * t[0]], y0 = s[2 * t[0] + 1];
    const float x1 = s[2 * t[1]], y1 = s[2 * t[1] + 1];
    const float x2 = s[2 * t[2]], y2 = s[2 * t[2] + 1];
    const float d = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
    if (std::abs(d) < 1e-9f) return false;
    l[1] = ((x - x0) * (y2 - y0) - (x2 - x0) * (y - y0)) / d;
    l[2] = ((x1 - x0) * (y - y0) - (x - x0) * (y1 - y0)) / d;
    l[0] = 1 - l[1] - l[2];
    return true;
}

// floor(v) as an int clamped to [lo, hi]; NaN gives lo. (A plain int cast of
// a coordinate outside the int range is undefined.)
int floorClamped(float v, int lo, int hi) {
    if (!(v >= float(lo))) return lo;
    if (v >= float(hi)) return hi;
    return std::clamp(int(std::floor(v)), lo, hi);
}
int ceilClamped(float v, int lo, int hi) {
    if (!(v >= float(lo))) return lo;
    if (v >= float(hi)) return hi;
    return std::clamp(int(std::ceil(v)), lo, hi);
}

bool inside(const float l[3]) { return l[0] >= -kInsideSlack && l[1] >= -kInsideSlack && l[2] >= -kInsideSlack; }

// Bilinear sample of an RGB image at (x, y), clamped to the border.
void bilinear(const Image& img, float x, float y, float out[3]) {
    x = x == x ? std::clamp(x, 0.f, float(img.width - 1)) : 0.f;  // NaN: the corner
    y = y == y ? std::clamp(y, 0.f, float(img.height - 1)) : 0.f;
    const int x0 = std::min(int(x), img.width - 2 < 0 ? 0 : img.width - 2);
    const int y0 = std::min(int(y), img.height - 2 < 0 ? 0 : img.height - 2);
    const int x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
    const float fx = x - x0, fy = y - y0;
    const uint8_t *a = img.pixel(x0, y0), *b = img.pixel(x1, y0), *c = img.pixel(x0, y1), *d = img.pixel(x1, y1);
    for (int k = 0; k < 3; ++k)
        out[k] = (1 - fy) * ((1 - fx) * a[k] + fx * b[k]) + fy * ((1 - fx) * c[k] + fx * d[k]);
}

}  // namespace

Image warpBySimilarity(const Image& src, const Similarity& outToSrc) {
    if (src.empty()) throw std::invalid_argument("warpBySimilarity: empty image");
    Image out(src.width, src.height);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) {
            float xy[2] = {float(x), float(y)}, rgb[3];
            outToSrc.applyInPlace(xy, 1);
            bilinear(src, xy[0], xy[1], rgb);
            for (int k = 0; k < 3; ++k) out.pixel(x, y)[k] = uint8_t(std::clamp(std::lround(rgb[k]), 0L, 255L));
        }
    return out;
}

PiecewiseAffineWarp::PiecewiseAffineWarp(Shape frameShape, std::vector<Triangle> triangles, int width, int height)
    : frameShape_(std::move(frameShape)), triangles_(std::move(triangles)), width_(width), height_(height) {
    if (width <= 0 || height <= 0) throw std::invalid_argument("PiecewiseAffineWarp: empty texture raster");
    if (int64_t(width) * height > kMaxRasterPixels)
        throw std::invalid_argument("PiecewiseAffineWarp: texture raster " + std::to_string(width) + "x" +
                                    std::to_string(height) + " is larger than " + std::to_string(kMaxRasterPixels) +
                                    " pixels");
    if (!frameShape_.allFinite()) throw std::invalid_argument("PiecewiseAffineWarp: the mesh is not finite");
    const int64_t points = frameShape_.size() / 2;
    int64_t work = 0;  // pixel tests the rasterisation below will make
    for (const auto& t : triangles_) {
        for (int v : t)
            if (v < 0 || v >= points)
                throw std::invalid_argument("PiecewiseAffineWarp: triangle refers to point " + std::to_string(v) +
                                            " outside the shape of " + std::to_string(points));
        float minX = 1e30f, maxX = -1e30f, minY = 1e30f, maxY = -1e30f;
        for (int v : t) {
            minX = std::min(minX, frameShape_[2 * v]), maxX = std::max(maxX, frameShape_[2 * v]);
            minY = std::min(minY, frameShape_[2 * v + 1]), maxY = std::max(maxY, frameShape_[2 * v + 1]);
        }
        const int64_t w = ceilClamped(maxX, -1, width) - floorClamped(minX, -1, width) + 1;
        const int64_t h = ceilClamped(maxY, -1, height) - floorClamped(minY, -1, height) + 1;
        work += w * h;
        if (work > kMaxRasterWork)
            throw std::invalid_argument("PiecewiseAffineWarp: the triangles' bounding boxes cover more than " +
                                        std::to_string(kMaxRasterWork) + " raster pixels in all");
    }
    rasterIndex_.assign(size_t(width) * height, -1);
    for (size_t ti = 0; ti < triangles_.size(); ++ti) {
        const Triangle& t = triangles_[ti];
        float minX = 1e30f, maxX = -1e30f, minY = 1e30f, maxY = -1e30f;
        for (int v : t) {
            minX = std::min(minX, frameShape_[2 * v]), maxX = std::max(maxX, frameShape_[2 * v]);
            minY = std::min(minY, frameShape_[2 * v + 1]), maxY = std::max(maxY, frameShape_[2 * v + 1]);
        }
        const int y0 = floorClamped(minY, 0, height - 1), y1 = ceilClamped(maxY, -1, height - 1);
        const int x0 = floorClamped(minX, 0, width - 1), x1 = ceilClamped(maxX, -1, width - 1);
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                float l[3];
                if (rasterIndex_[size_t(y) * width + x] >= 0 || !barycentric(frameShape_, t, float(x), float(y), l) ||
                    !inside(l))
                    continue;
                rasterIndex_[size_t(y) * width + x] = 0;  // claimed; numbered below in raster order
                pixelTriangle_.push_back(int(ti));
                pixels_.push_back(y * width + x);
                bary_.insert(bary_.end(), l, l + 3);
            }
    }
    if (pixels_.empty()) throw std::invalid_argument("PiecewiseAffineWarp: the mesh covers no texture pixel");
    // Raster order makes the texture vector an image scan, friendlier to compression and GPUs.
    std::vector<size_t> order(pixels_.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return pixels_[a] < pixels_[b]; });
    std::vector<int> px(order.size()), tri(order.size());
    std::vector<float> bc(3 * order.size());
    for (size_t i = 0; i < order.size(); ++i) {
        px[i] = pixels_[order[i]];
        tri[i] = pixelTriangle_[order[i]];
        std::copy_n(&bary_[3 * order[i]], 3, &bc[3 * i]);
        rasterIndex_[px[i]] = int(i);
    }
    pixels_.swap(px);
    pixelTriangle_.swap(tri);
    bary_.swap(bc);
    // Feather weights from the (chessboard) distance to the outside, by repeated erosion.
    alpha_.assign(pixels_.size(), 1.f);
    std::vector<uint8_t> in(size_t(width) * height, 0);
    for (int p : pixels_) in[p] = 1;
    for (int ring = 1; ring <= kFeather; ++ring) {
        std::vector<uint8_t> next = in;
        for (size_t i = 0; i < pixels_.size(); ++i) {
            const int p = pixels_[i], x = p % width, y = p / width;
            if (!in[p]) continue;
            bool edge = false;
            for (int dy = -1; dy <= 1 && !edge; ++dy)
                for (int dx = -1; dx <= 1 && !edge; ++dx) {
                    const int nx = x + dx, ny = y + dy;
                    edge = nx < 0 || ny < 0 || nx >= width || ny >= height || !in[size_t(ny) * width + nx];
                }
            if (edge) {
                alpha_[i] = float(ring) / float(kFeather + 1);
                next[p] = 0;
            }
        }
        in.swap(next);
    }
}

void PiecewiseAffineWarp::sample(const Image& image, const Shape& shape, float* texture) const {
    if (shape.size() != frameShape_.size())
        throw std::invalid_argument("PiecewiseAffineWarp::sample: shape has " + std::to_string(shape.size() / 2) +
                                    " points, the mesh " + std::to_string(frameShape_.size() / 2));
    if (image.empty()) throw std::invalid_argument("PiecewiseAffineWarp::sample: empty image");
    for (size_t i = 0; i < pixels_.size(); ++i) {
        const Triangle& t = triangles_[pixelTriangle_[i]];
        const float* l = &bary_[3 * i];
        const float x = l[0] * shape[2 * t[0]] + l[1] * shape[2 * t[1]] + l[2] * shape[2 * t[2]];
        const float y = l[0] * shape[2 * t[0] + 1] + l[1] * shape[2 * t[1] + 1] + l[2] * shape[2 * t[2] + 1];
        bilinear(image, x, y, texture + 3 * i);
    }
}

void PiecewiseAffineWarp::render(const float* texture, const Shape& shape, Image& image,
                                 std::vector<uint8_t>* coverage, bool feather) const {
    if (shape.size() != frameShape_.size())
        throw std::invalid_argument("PiecewiseAffineWarp::render: shape has " + std::to_string(shape.size() / 2) +
                                    " points, the mesh " + std::to_string(frameShape_.size() / 2));
    if (coverage) coverage->assign(size_t(image.width) * image.height, 0);
    for (const Triangle& t : triangles_) {
        float minX = 1e30f, maxX = -1e30f, minY = 1e30f, maxY = -1e30f;
        for (int v : t) {
            minX = std::min(minX, shape[2 * v]), maxX = std::max(maxX, shape[2 * v]);
            minY = std::min(minY, shape[2 * v + 1]), maxY = std::max(maxY, shape[2 * v + 1]);
        }
        const int y0 = floorClamped(minY, 0, image.height - 1), y1 = ceilClamped(maxY, -1, image.height - 1);
        const int x0 = floorClamped(minX, 0, image.width - 1), x1 = ceilClamped(maxX, -1, image.width - 1);
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                float l[3];
                if (!barycentric(shape, t, float(x), float(y), l) || !inside(l)) continue;
                // The same point in the texture frame, sampled bilinearly from the texture
                // pixels that exist (weights renormalised at the mesh border).
                const float u = l[0] * frameShape_[2 * t[0]] + l[1] * frameShape_[2 * t[1]] + l[2] * frameShape_[2 * t[2]];
                const float v = l[0] * frameShape_[2 * t[0] + 1] + l[1] * frameShape_[2 * t[1] + 1] +
                                l[2] * frameShape_[2 * t[2] + 1];
                // Outside the raster (or not finite) falls back to its border: no pixel there.
                const int iu = floorClamped(u, -2, width_), iv = floorClamped(v, -2, height_);
                const float fu = u - iu, fv = v - iv;
                float acc[3] = {0, 0, 0}, wsum = 0, alpha = 0;
                for (int dy = 0; dy < 2; ++dy)
                    for (int dx = 0; dx < 2; ++dx) {
                        const int px = iu + dx, py = iv + dy;
                        if (px < 0 || py < 0 || px >= width_ || py >= height_) continue;
                        const int idx = rasterIndex_[size_t(py) * width_ + px];
                        if (idx < 0) continue;
                        const float w = (dx ? fu : 1 - fu) * (dy ? fv : 1 - fv);
                        for (int k = 0; k < 3; ++k) acc[k] += w * texture[3 * idx + k];
                        alpha += w * alpha_[idx];
                        wsum += w;
                    }
                if (wsum < 1e-6f) continue;
                uint8_t* p = image.pixel(x, y);
                const float a = feather ? alpha / wsum : 1.f;
                for (int k = 0; k < 3; ++k)
                    p[k] = uint8_t(std::clamp(std::lround(a * acc[k] / wsum + (1 - a) * p[k]), 0L, 255L));
                if (coverage) (*coverage)[size_t(y) * image.width + x] = 1;
            }
    }
}

}  // namespace mp::aam

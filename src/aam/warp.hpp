#pragma once
// Piecewise-affine warp between an image and the texture frame (the mean shape
// drawn at texture resolution). Each triangle of the mesh maps affinely, so a
// texture pixel keeps its triangle and barycentric coordinates for any shape:
// they are computed once and sampling is a weighted sum of three vertices.
#include <cstdint>
#include <vector>

#include "aam/delaunay.hpp"
#include "aam/image.hpp"
#include "aam/shape.hpp"

namespace mp::aam {

// The image resampled so that output pixel p shows src at outToSrc(p) (bilinear,
// clamped at the border): e.g. a frame brought to the reference pose.
Image warpBySimilarity(const Image& src, const Similarity& outToSrc);

class PiecewiseAffineWarp {
public:
    PiecewiseAffineWarp() = default;
    // `frameShape`: the mesh vertices in texture-frame pixels (pixel centres at integers);
    // the texture is the pixels of a width x height raster inside the mesh.
    PiecewiseAffineWarp(Shape frameShape, std::vector<Triangle> triangles, int width, int height);

    int width() const { return width_; }
    int height() const { return height_; }
    int pixelCount() const { return int(pixels_.size()); }
    int textureSize() const { return 3 * pixelCount(); }        // RGB per pixel
    const std::vector<int>& pixels() const { return pixels_; }  // y * width + x of each texture pixel
    const std::vector<Triangle>& triangles() const { return triangles_; }
    const Shape& frameShape() const { return frameShape_; }

    // Image -> texture: the image sampled (bilinearly) at the points where `shape`
    // (image pixels) puts each texture pixel. `texture` receives textureSize() floats, 0..255.
    void sample(const Image& image, const Shape& shape, float* texture) const;

    // Texture -> image: draws the texture warped onto `shape` over `image` (only the
    // pixels inside the mesh change). `coverage`, if given, is set to 1 where drawn.
    // With `feather`, the outermost kFeather texture pixels fade into the image so the
    // mesh border (where face meets background) leaves no seam.
    void render(const float* texture, const Shape& shape, Image& image, std::vector<uint8_t>* coverage = nullptr,
                bool feather = false) const;

    static constexpr int kFeather = 3;
    // Bounds on a mesh: the raster's pixels, and the pixel tests of rasterising
    // every triangle's bounding box (overlapping triangles cost each time).
    static constexpr int64_t kMaxRasterPixels = int64_t(1) << 24;
    static constexpr int64_t kMaxRasterWork = int64_t(1) << 26;

private:
    Shape frameShape_;
    std::vector<Triangle> triangles_;
    int width_ = 0, height_ = 0;
    std::vector<int> pixels_, pixelTriangle_;
    std::vector<float> bary_;         // 3 per texture pixel
    std::vector<int> rasterIndex_;    // width*height: texture pixel index or -1
    std::vector<float> alpha_;        // per texture pixel: 1 inside, fading over the border
};

}  // namespace mp::aam

#include "aam/image.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

// Static so no other translation unit's copy of stb can clash with these.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_NO_STDIO
#define STBI_ONLY_PNG
#define STBI_ONLY_JPEG
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#endif
#include <stb_image.h>
#include <stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace mp::aam {

void requireSize(const Image& img, int w, int h, const std::string& what) {
    if (img.width != w || img.height != h || img.rgb.size() != size_t(w) * h * 3)
        throw std::invalid_argument(what + " is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                                    " but " + std::to_string(w) + "x" + std::to_string(h) + " RGB was expected");
}

namespace {
void appendBytes(void* ctx, void* data, int size) {
    auto* v = static_cast<std::vector<uint8_t>*>(ctx);
    v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
}
}  // namespace

std::vector<uint8_t> encodeJpeg(const Image& img, int quality) {
    std::vector<uint8_t> out;
    if (quality < 1 || quality > 100) throw std::invalid_argument("encodeJpeg: quality must be 1..100");
    if (!stbi_write_jpg_to_func(appendBytes, &out, img.width, img.height, 3, img.rgb.data(), quality))
        throw std::runtime_error("JPEG encoding failed");
    return out;
}

std::vector<uint8_t> encodePng(const Image& img) {
    std::vector<uint8_t> out;
    if (!stbi_write_png_to_func(appendBytes, &out, img.width, img.height, 3, img.rgb.data(), img.width * 3))
        throw std::runtime_error("PNG encoding failed");
    return out;
}

Image decodeImage(const uint8_t* data, size_t size) {
    int w = 0, h = 0, channels = 0;
    if (size > size_t(std::numeric_limits<int>::max())) throw std::runtime_error("image data too large");
    uint8_t* px = stbi_load_from_memory(data, int(size), &w, &h, &channels, 3);
    // stb_image tries each format in turn, so its reason may be the last format's ("bad png sig" for a damaged JPEG).
    if (!px)
        throw std::runtime_error(std::string("cannot decode image: damaged, or not a PNG or JPEG (stb_image: ") +
                                 stbi_failure_reason() + ")");
    Image img(w, h);
    std::copy(px, px + img.rgb.size(), img.rgb.begin());
    stbi_image_free(px);
    return img;
}

bool imageSize(const uint8_t* data, size_t size, int& width, int& height) {
    int channels = 0;
    if (size > size_t(std::numeric_limits<int>::max())) return false;
    return stbi_info_from_memory(data, int(size), &width, &height, &channels) != 0;
}

Image tile(const std::vector<Image>& images, int columns) {
    if (images.empty() || columns <= 0) throw std::invalid_argument("tile: no images or no columns");
    const int w = images[0].width, h = images[0].height;
    const int cols = std::min<int>(columns, int(images.size()));
    const int rows = (int(images.size()) + cols - 1) / cols;
    Image out(w * cols, h * rows);
    for (size_t i = 0; i < images.size(); ++i) {
        requireSize(images[i], w, h, "tile: image " + std::to_string(i));
        const int ox = int(i % cols) * w, oy = int(i / cols) * h;
        for (int y = 0; y < h; ++y) std::copy_n(images[i].pixel(0, y), 3 * w, out.pixel(ox, oy + y));
    }
    return out;
}

Image crop(const Image& img, int x, int y, int w, int h) {
    const int x0 = std::max(0, x), y0 = std::max(0, y);
    const int x1 = std::min(img.width, x + w), y1 = std::min(img.height, y + h);
    if (x1 <= x0 || y1 <= y0) throw std::invalid_argument("crop: the region lies outside the image");
    Image out(x1 - x0, y1 - y0);
    for (int r = y0; r < y1; ++r) std::copy_n(img.pixel(x0, r), 3 * out.width, out.pixel(0, r - y0));
    return out;
}

namespace {

// Per output index along one axis: the input indices and weights that make it.
// Shrinking, the input cells it covers weighted by overlap; enlarging, the two
// nearest (bilinear between pixel centres).
std::vector<std::vector<std::pair<int, float>>> axisWeights(int from, int to) {
    std::vector<std::vector<std::pair<int, float>>> w(static_cast<size_t>(to));
    const double step = double(from) / to;
    for (int o = 0; o < to; ++o) {
        if (step >= 1) {
            const double a = o * step, b = (o + 1) * step;
            for (int i = int(a); i < std::min(from, int(std::ceil(b))); ++i) {
                const double overlap = std::min(b, i + 1.0) - std::max(a, double(i));
                if (overlap > 1e-9) w[size_t(o)].emplace_back(i, float(overlap / step));
            }
        } else {
            const double c = std::clamp((o + 0.5) * step - 0.5, 0.0, from - 1.0);
            const int i = std::min(int(c), from - 1), j = std::min(i + 1, from - 1);
            w[size_t(o)] = {{i, float(1 - (c - i))}, {j, float(c - i)}};
        }
    }
    return w;
}

}  // namespace

Image resized(const Image& img, int w, int h) {
    if (img.empty() || w <= 0 || h <= 0) throw std::invalid_argument("resized: empty image or size");
    const auto wx = axisWeights(img.width, w), wy = axisWeights(img.height, h);
    std::vector<float> rows(size_t(h) * img.width * 3, 0.f);  // vertical pass first
    for (int y = 0; y < h; ++y)
        for (const auto& [iy, f] : wy[size_t(y)])
            for (int x = 0; x < img.width; ++x)
                for (int c = 0; c < 3; ++c) rows[(size_t(y) * img.width + x) * 3 + c] += f * img.pixel(x, iy)[c];
    Image out(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) {
                float v = 0;
                for (const auto& [ix, f] : wx[size_t(x)]) v += f * rows[(size_t(y) * img.width + ix) * 3 + c];
                out.pixel(x, y)[c] = uint8_t(std::clamp(std::lround(v), 0L, 255L));
            }
    return out;
}

double psnr(const Image& a, const Image& b, const std::vector<uint8_t>& mask) {
    requireSize(b, a.width, a.height, "psnr: second image");
    const size_t n = size_t(a.width) * a.height;
    if (!mask.empty() && mask.size() != n) throw std::invalid_argument("psnr: mask size differs from the image");
    double se = 0;
    size_t count = 0;
    for (size_t i = 0; i < n; ++i) {
        if (!mask.empty() && !mask[i]) continue;
        for (int c = 0; c < 3; ++c) {
            const double d = double(a.rgb[3 * i + c]) - b.rgb[3 * i + c];
            se += d * d;
        }
        count += 3;
    }
    if (count == 0) throw std::invalid_argument("psnr: the mask selects no pixels");
    const double mse = se / count;
    return mse == 0 ? std::numeric_limits<double>::infinity() : 10 * std::log10(255.0 * 255.0 / mse);
}

namespace {

std::vector<double> luma(const Image& img) {
    std::vector<double> y(size_t(img.width) * img.height);
    for (size_t i = 0; i < y.size(); ++i)
        y[i] = 0.299 * img.rgb[3 * i] + 0.587 * img.rgb[3 * i + 1] + 0.114 * img.rgb[3 * i + 2];
    return y;
}

// Separable Gaussian blur (11 taps, sigma 1.5), clamped at the border.
std::vector<double> blurred(const std::vector<double>& v, int w, int h) {
    constexpr int kRadius = 5;
    std::array<double, 2 * kRadius + 1> g{};
    double total = 0;
    for (int i = -kRadius; i <= kRadius; ++i) total += g[size_t(i + kRadius)] = std::exp(-i * i / (2 * 1.5 * 1.5));
    for (double& x : g) x /= total;
    std::vector<double> tmp(v.size()), out(v.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double s = 0;
            for (int i = -kRadius; i <= kRadius; ++i) s += g[size_t(i + kRadius)] * v[size_t(y) * w + std::clamp(x + i, 0, w - 1)];
            tmp[size_t(y) * w + x] = s;
        }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double s = 0;
            for (int i = -kRadius; i <= kRadius; ++i) s += g[size_t(i + kRadius)] * tmp[size_t(std::clamp(y + i, 0, h - 1)) * w + x];
            out[size_t(y) * w + x] = s;
        }
    return out;
}

}  // namespace

double ssim(const Image& a, const Image& b, const std::vector<uint8_t>& mask) {
    requireSize(b, a.width, a.height, "ssim: second image");
    const size_t n = size_t(a.width) * a.height;
    if (!mask.empty() && mask.size() != n) throw std::invalid_argument("ssim: mask size differs from the image");
    const std::vector<double> x = luma(a), y = luma(b);
    std::vector<double> xx(n), yy(n), xy(n);
    for (size_t i = 0; i < n; ++i) xx[i] = x[i] * x[i], yy[i] = y[i] * y[i], xy[i] = x[i] * y[i];
    const auto mx = blurred(x, a.width, a.height), my = blurred(y, a.width, a.height);
    const auto sxx = blurred(xx, a.width, a.height), syy = blurred(yy, a.width, a.height),
               sxy = blurred(xy, a.width, a.height);
    constexpr double c1 = (0.01 * 255) * (0.01 * 255), c2 = (0.03 * 255) * (0.03 * 255);
    double sum = 0;
    size_t count = 0;
    for (size_t i = 0; i < n; ++i) {
        if (!mask.empty() && !mask[i]) continue;
        const double vx = sxx[i] - mx[i] * mx[i], vy = syy[i] - my[i] * my[i], cxy = sxy[i] - mx[i] * my[i];
        sum += (2 * mx[i] * my[i] + c1) * (2 * cxy + c2) / ((mx[i] * mx[i] + my[i] * my[i] + c1) * (vx + vy + c2));
        ++count;
    }
    if (count == 0) throw std::invalid_argument("ssim: empty mask");
    return sum / double(count);
}

}  // namespace mp::aam

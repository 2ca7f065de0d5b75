#pragma once
// An 8-bit RGB image, rows top to bottom, pixels interleaved R, G, B.
#include <cstdint>
#include <string>
#include <vector>

namespace mp::aam {

struct Image {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgb(size_t(w) * h * 3, 0) {}
    uint8_t* pixel(int x, int y) { return &rgb[(size_t(y) * width + x) * 3]; }
    const uint8_t* pixel(int x, int y) const { return &rgb[(size_t(y) * width + x) * 3]; }
    bool empty() const { return width == 0 || height == 0; }
};

// Throws std::invalid_argument naming `what` when the image is not w x h RGB.
void requireSize(const Image& img, int w, int h, const std::string& what);

// PNG bytes of an image and back (stb); decode throws std::runtime_error on bad data.
std::vector<uint8_t> encodePng(const Image& img);
std::vector<uint8_t> encodeJpeg(const Image& img, int quality);  // quality 1..100
Image decodeImage(const uint8_t* data, size_t size);
// The size an encoded image declares in its header, without decoding it; false if it is no image.
bool imageSize(const uint8_t* data, size_t size, int& width, int& height);

// Images laid out in a grid, row by row, `columns` wide (all the size of the first;
// a last partial row is padded black)..
Image tile(const std::vector<Image>& images, int columns);

// The w x h region at (x, y), clipped to the image. Throws if nothing is left.
Image crop(const Image& img, int x, int y, int w, int h);

// The image scaled to w x h: each output pixel the mean of the input pixels
// it covers (bilinear when enlarging). Throws for an empty image or size.
Image resized(const Image& img, int w, int h);

// Peak signal-to-noise ratio (dB, peak 255) of b against a over the pixels where
// mask != 0 (all pixels when mask is empty). Throws for mismatched sizes or an empty mask.
double psnr(const Image& a, const Image& b, const std::vector<uint8_t>& mask = {});

// Structural similarity (Wang et al. 2004: 11x11 Gaussian window, sigma 1.5,
// on luma) of b against a, averaged over the pixels where mask != 0 (all when
// empty). Throws like psnr.
double ssim(const Image& a, const Image& b, const std::vector<uint8_t>& mask = {});

}  // namespace mp::aam

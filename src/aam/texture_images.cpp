#include "aam/texture_images.hpp"

#include <algorithm>
#include <cmath>

#include "aam/quantise.hpp"

namespace mp::aam {

TextureImages textureImages(const AamModel& model) {
    const PiecewiseAffineWarp& warp = model.warp();
    const std::vector<int>& pixels = warp.pixels();
    const size_t plane = size_t(warp.width()) * warp.height() * 4;
    const int modes = model.paramCount(), channels = warp.textureSize();

    TextureImages t;
    t.width = warp.width();
    t.height = warp.height();
    t.mean.assign(plane, 0);
    const Eigen::VectorXf& mean = model.parts().meanTexture;
    for (size_t k = 0; k < pixels.size(); ++k) {
        uint8_t* texel = &t.mean[size_t(pixels[k]) * 4];
        for (int c = 0; c < 3; ++c) texel[c] = uint8_t(std::lround(std::clamp(mean[3 * k + c], 0.f, 255.f)));
        texel[3] = 255;
    }

    // Quantising the dequantised 8-bit basis again gives back the stored integers
    // and scales: each mode's peak is 127 * its scale.
    const Quantised q = quantiseColumns(model.parts().textureBasis, 8);
    const int8_t* stored = reinterpret_cast<const int8_t*>(q.array.bytes.data());
    t.basis.assign(plane * modes, 0);
    for (int p = 0; p < modes; ++p) {
        const int8_t* mode = stored + size_t(p) * channels;
        int8_t* image = t.basis.data() + size_t(p) * plane;
        for (size_t k = 0; k < pixels.size(); ++k)
            std::copy_n(mode + 3 * k, 3, image + size_t(pixels[k]) * 4);
    }
    t.basisScale.assign(q.scales.data(), q.scales.data() + modes);
    return t;
}

std::vector<uint8_t> interiorImages(const MouthInterior& interior) {
    const PiecewiseAffineWarp& w = interior.warp();
    const size_t image = size_t(w.width()) * w.height() * 4, T = size_t(w.textureSize());
    std::vector<uint8_t> out(image * size_t(interior.count()), 0);
    for (int k = 0; k < interior.count(); ++k)
        for (int i = 0; i < w.pixelCount(); ++i) {
            uint8_t* px = &out[size_t(k) * image + 4 * size_t(w.pixels()[size_t(i)])];
            std::copy_n(&interior.exemplars()[size_t(k) * T + 3 * size_t(i)], 3, px);
            px[3] = 255;
        }
    return out;
}

std::vector<uint8_t> toRgba(const Image& image) {
    std::vector<uint8_t> rgba(size_t(image.width) * image.height * 4);
    for (size_t i = 0, n = size_t(image.width) * image.height; i < n; ++i) {
        std::copy_n(&image.rgb[3 * i], 3, &rgba[4 * i]);
        rgba[4 * i + 3] = 255;
    }
    return rgba;
}

}  // namespace mp::aam

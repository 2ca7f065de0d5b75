#pragma once
// The AAM's appearance laid out for a GPU renderer: the mean texture and each
// basis texture as an RGBA image of the texture frame (one texel per raster
// pixel, so a fragment shader samples them directly at the mesh's texture
// coordinates), the basis quantised to 8 bits with one scale per mode.
#include <cstdint>
#include <vector>

#include "aam/image.hpp"
#include "aam/model.hpp"

namespace mp::aam {

struct TextureImages {
    int width = 0, height = 0;       // the texture frame (warp().width() x height())
    std::vector<uint8_t> mean;       // width*height*4 RGBA; alpha 255 inside the mesh, 0 outside
    std::vector<int8_t> basis;       // paramCount() images of width*height*4, RGBA with A = 0
    std::vector<float> basisScale;   // per mode: texture = mean + sum_p c_p * basisScale_p * basis_p
};

// Reuses the model's own 8-bit quantisation when it was saved with 8 bits (the
// basis then comes out exactly as stored); a 16-bit basis is requantised per mode.
TextureImages textureImages(const AamModel& model);

// The mouth interior's exemplars, one RGBA image each of its raster
// (width*height*4 bytes, images one after the other): alpha 255 inside the
// canonical mouth, 0 (and black) outside, as the mean texture.
std::vector<uint8_t> interiorImages(const MouthInterior& interior);
// RGB -> RGBA with alpha 255 (WebGL has no RGB8 upload path that every browser
// accepts with UNPACK_ALIGNMENT 4 at odd widths).
std::vector<uint8_t> toRgba(const Image& image);

}  // namespace mp::aam

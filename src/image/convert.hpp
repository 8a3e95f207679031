#pragma once
#include <cstddef>
#include <cstdint>

#include "image/image.hpp"
#include "simd/colour.hpp"

namespace sh {

// ITU-R BT.601 luma in 8-bit fixed point; the weights sum to 256, so grey stays grey.
inline std::uint8_t luma(const std::uint8_t* rgb) {
  return static_cast<std::uint8_t>((77 * rgb[0] + 150 * rgb[1] + 29 * rgb[2] + 128) >> 8);
}

// dst must already have src's size; src is RGB or grey (copied).
inline void to_grey(const ImageU8& src, ImageU8& dst) {
  const std::size_t n = dst.pixels.size();
  if (src.channels == 1) {
    for (std::size_t i = 0; i < n; ++i) dst.pixels[i] = src.pixels[i];
    return;
  }
  simd::rgb_to_grey_neon(src.pixels.data(), static_cast<int>(n), dst.pixels.data());
}

}  // namespace sh

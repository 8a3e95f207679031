#pragma once
#include <cstddef>
#include <cstdint>

#include "image/image.hpp"
#include "simd/colour.hpp"

namespace sh {

// BT.601 luma (simd/colour.hpp); dst must already have src's size; a grey src is copied.
inline void to_grey(const ImageU8& src, ImageU8& dst) {
  const std::size_t n = dst.pixels.size();
  if (src.channels == 1) {
    for (std::size_t i = 0; i < n; ++i) dst.pixels[i] = src.pixels[i];
    return;
  }
  simd::rgb_to_grey_neon(src.pixels.data(), static_cast<int>(n), dst.pixels.data());
}

}  // namespace sh

#pragma once
#include <cstdint>

namespace sh::simd {

// BT.601 luma of n interleaved RGB pixels: (77 R + 150 G + 29 B + 128) >> 8.
void rgb_to_grey_neon(const uint8_t* rgb, int n, uint8_t* grey);
void rgb_to_grey_scalar(const uint8_t* rgb, int n, uint8_t* grey);

}  // namespace sh::simd

#pragma once
#include <cstdint>

namespace sh::simd {

// BT.601 luma of n interleaved RGB pixels: (77 R + 150 G + 29 B + 128) >> 8.
void rgb_to_grey_neon(const uint8_t* rgb, int n, uint8_t* grey);
void rgb_to_grey_scalar(const uint8_t* rgb, int n, uint8_t* grey);

// n pixels (n even) of YUYV (Y0 U Y1 V per pixel pair, BT.601 limited range, as USB
// cameras send it) to interleaved RGB. Coefficients in 1/64 so that the NEON kernel stays
// in 16-bit lanes: c = 75 (Y - 16), d = U - 128, e = V - 128,
//   R = (c + 102 e + 32) >> 6,  G = (c - 25 d - 52 e + 32) >> 6,  B = (c + 129 d + 32) >> 6,
// each clamped to [0, 255].
void yuyv_to_rgb_neon(const uint8_t* yuyv, int n, uint8_t* rgb);
void yuyv_to_rgb_scalar(const uint8_t* yuyv, int n, uint8_t* rgb);

}  // namespace sh::simd

#pragma once
#include <cstddef>
#include <cstdint>

namespace sh::simd {

// Source coordinates carry 5 fractional bits, as OpenCV's INTER_BITS: the bilinear
// weights (32 - fx)(32 - fy) .. fx fy sum to 1024, so the blend is
// (w00 p00 + w01 p01 + w10 p10 + w11 p11 + 512) >> 10, bit for bit OpenCV's 8-bit remap.
inline constexpr int kRemapFractionBits = 5;
inline constexpr int kRemapFractionScale = 1 << kRemapFractionBits;

// Output pixel i blends the 2x2 source block whose top-left pixel is number tap[i] of a
// source with `stride` pixels per row; frac_x[i], frac_y[i] < 32 are its fractions. The
// whole block must lie inside the source (the caller handles the border).
void remap_rgb_neon(const uint8_t* src, std::ptrdiff_t stride, const int32_t* tap, const uint8_t* frac_x,
                    const uint8_t* frac_y, int n, uint8_t* dst);
void remap_rgb_scalar(const uint8_t* src, std::ptrdiff_t stride, const int32_t* tap, const uint8_t* frac_x,
                      const uint8_t* frac_y, int n, uint8_t* dst);
void remap_grey_neon(const uint8_t* src, std::ptrdiff_t stride, const int32_t* tap, const uint8_t* frac_x,
                     const uint8_t* frac_y, int n, uint8_t* dst);
void remap_grey_scalar(const uint8_t* src, std::ptrdiff_t stride, const int32_t* tap, const uint8_t* frac_x,
                       const uint8_t* frac_y, int n, uint8_t* dst);

// The blend of four taps with fractions fx, fy (both kernels' arithmetic, for the border too).
inline uint8_t bilinear_blend(int p00, int p01, int p10, int p11, int fx, int fy) {
  const int top = (kRemapFractionScale - fx) * p00 + fx * p01;
  const int bottom = (kRemapFractionScale - fx) * p10 + fx * p11;
  return static_cast<uint8_t>(((kRemapFractionScale - fy) * top + fy * bottom + 512) >> 10);
}

}  // namespace sh::simd

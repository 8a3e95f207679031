#include "colour.hpp"

#include "neon.hpp"

namespace sh::simd {

void rgb_to_grey_scalar(const uint8_t* rgb, int n, uint8_t* grey) {
  for (int i = 0; i < n; ++i)
    grey[i] = static_cast<uint8_t>((77 * rgb[3 * i] + 150 * rgb[3 * i + 1] + 29 * rgb[3 * i + 2] + 128) >> 8);
}

void rgb_to_grey_neon(const uint8_t* rgb, int n, uint8_t* grey) {
  const uint8x8_t wr = vdup_n_u8(77), wg = vdup_n_u8(150), wb = vdup_n_u8(29);
  int i = 0;
  for (; i + 16 <= n; i += 16) {
    const uint8x16x3_t p = vld3q_u8(rgb + 3 * i);
    uint16x8_t lo = vmull_u8(vget_low_u8(p.val[0]), wr);
    lo = vmlal_u8(lo, vget_low_u8(p.val[1]), wg);
    lo = vmlal_u8(lo, vget_low_u8(p.val[2]), wb);
    uint16x8_t hi = vmull_u8(vget_high_u8(p.val[0]), wr);
    hi = vmlal_u8(hi, vget_high_u8(p.val[1]), wg);
    hi = vmlal_u8(hi, vget_high_u8(p.val[2]), wb);
    vst1q_u8(grey + i, vcombine_u8(vrshrn_n_u16(lo, 8), vrshrn_n_u16(hi, 8)));
  }
  rgb_to_grey_scalar(rgb + 3 * i, n - i, grey + i);
}

}  // namespace sh::simd

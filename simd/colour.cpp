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

namespace sh::simd {
namespace {

constexpr int kLuma = 75, kRedV = 102, kGreenU = 25, kGreenV = 52, kBlueU = 129;

uint8_t clamp_shifted(int sum) {
  const int v = (sum + 32) >> 6;
  return static_cast<uint8_t>(v < 0 ? 0 : v > 255 ? 255 : v);
}

// The R, G, B of luma terms `y` (8 pixels) sharing the chroma terms; the saturating adds
// only saturate where the result clamps to 255 anyway, so they match the scalar sums.
uint8x8x3_t rgb_of(int16x8_t y, int16x8_t red_v, int16x8_t green_uv, int16x8_t blue_u) {
  uint8x8x3_t out;
  out.val[0] = vqrshrun_n_s16(vqaddq_s16(y, red_v), 6);
  out.val[1] = vqrshrun_n_s16(vaddq_s16(y, green_uv), 6);
  out.val[2] = vqrshrun_n_s16(vqaddq_s16(y, blue_u), 6);
  return out;
}

int16x8_t luma_term(uint8x8_t y) {
  return vmulq_n_s16(vsubq_s16(vreinterpretq_s16_u16(vmovl_u8(y)), vdupq_n_s16(16)), kLuma);
}

}  // namespace

void yuyv_to_rgb_scalar(const uint8_t* yuyv, int n, uint8_t* rgb) {
  for (int i = 0; i + 1 < n; i += 2, yuyv += 4, rgb += 6) {
    const int d = yuyv[1] - 128, e = yuyv[3] - 128;
    for (int k = 0; k < 2; ++k) {
      const int c = kLuma * (yuyv[2 * k] - 16);
      rgb[3 * k] = clamp_shifted(c + kRedV * e);
      rgb[3 * k + 1] = clamp_shifted(c - kGreenU * d - kGreenV * e);
      rgb[3 * k + 2] = clamp_shifted(c + kBlueU * d);
    }
  }
}

void yuyv_to_rgb_neon(const uint8_t* yuyv, int n, uint8_t* rgb) {
  int i = 0;
  for (; i + 16 <= n; i += 16) {
    // Lanes: even pixels' Y, U, odd pixels' Y, V; 8 pixel pairs.
    const uint8x8x4_t p = vld4_u8(yuyv + 2 * i);
    const int16x8_t d = vsubq_s16(vreinterpretq_s16_u16(vmovl_u8(p.val[1])), vdupq_n_s16(128));
    const int16x8_t e = vsubq_s16(vreinterpretq_s16_u16(vmovl_u8(p.val[3])), vdupq_n_s16(128));
    const int16x8_t red_v = vmulq_n_s16(e, kRedV);
    const int16x8_t green_uv = vnegq_s16(vmlaq_n_s16(vmulq_n_s16(d, kGreenU), e, kGreenV));
    const int16x8_t blue_u = vmulq_n_s16(d, kBlueU);
    const uint8x8x3_t even = rgb_of(luma_term(p.val[0]), red_v, green_uv, blue_u);
    const uint8x8x3_t odd = rgb_of(luma_term(p.val[2]), red_v, green_uv, blue_u);
    uint8x16x3_t out;
    for (int c = 0; c < 3; ++c) {
      const uint8x8x2_t z = vzip_u8(even.val[c], odd.val[c]);
      out.val[c] = vcombine_u8(z.val[0], z.val[1]);
    }
    vst3q_u8(rgb + 3 * i, out);
  }
  yuyv_to_rgb_scalar(yuyv + 2 * i, n - i, rgb + 3 * i);
}

}  // namespace sh::simd

#include "remap.hpp"

#include "neon.hpp"

namespace sh::simd {

namespace {

// One channel of eight pixels: horizontal blends in 16 bits (at most 32 * 255), the
// vertical one in 32, then the rounding shift of bilinear_blend.
uint8x8_t blend8(uint8x8_t p00, uint8x8_t p01, uint8x8_t p10, uint8x8_t p11, uint8x8_t fx, uint16x8_t fy) {
  const uint8x8_t gx = vsub_u8(vdup_n_u8(kRemapFractionScale), fx);
  const uint16x8_t top = vmlal_u8(vmull_u8(p00, gx), p01, fx);
  const uint16x8_t bottom = vmlal_u8(vmull_u8(p10, gx), p11, fx);
  const uint16x8_t gy = vsubq_u16(vdupq_n_u16(kRemapFractionScale), fy);
  uint32x4_t lo = vmull_u16(vget_low_u16(top), vget_low_u16(gy));
  lo = vmlal_u16(lo, vget_low_u16(bottom), vget_low_u16(fy));
  uint32x4_t hi = vmull_u16(vget_high_u16(top), vget_high_u16(gy));
  hi = vmlal_u16(hi, vget_high_u16(bottom), vget_high_u16(fy));
  const uint16x8_t sum = vcombine_u16(vrshrn_n_u32(lo, 10), vrshrn_n_u32(hi, 10));
  return vmovn_u16(sum);
}

// The four taps of eight RGB pixels, one lane per pixel (by lane: NEON has no gather).
struct RgbTaps {
  uint8x8x3_t p00, p01, p10, p11;
};

template <int lane>
void load_block_lane(const uint8_t* block, std::ptrdiff_t row_bytes, RgbTaps& t) {
  t.p00 = load_rgb_lane<lane>(block, t.p00);
  t.p01 = load_rgb_lane<lane>(block + 3, t.p01);
  t.p10 = load_rgb_lane<lane>(block + row_bytes, t.p10);
  t.p11 = load_rgb_lane<lane>(block + row_bytes + 3, t.p11);
}

RgbTaps load_rgb_taps(const uint8_t* src, std::ptrdiff_t row_bytes, const int32_t* tap) {
  RgbTaps t{};
  load_block_lane<0>(src + 3 * std::ptrdiff_t{tap[0]}, row_bytes, t);
  load_block_lane<1>(src + 3 * std::ptrdiff_t{tap[1]}, row_bytes, t);
  load_block_lane<2>(src + 3 * std::ptrdiff_t{tap[2]}, row_bytes, t);
  load_block_lane<3>(src + 3 * std::ptrdiff_t{tap[3]}, row_bytes, t);
  load_block_lane<4>(src + 3 * std::ptrdiff_t{tap[4]}, row_bytes, t);
  load_block_lane<5>(src + 3 * std::ptrdiff_t{tap[5]}, row_bytes, t);
  load_block_lane<6>(src + 3 * std::ptrdiff_t{tap[6]}, row_bytes, t);
  load_block_lane<7>(src + 3 * std::ptrdiff_t{tap[7]}, row_bytes, t);
  return t;
}

struct GreyTaps {
  uint8x8_t p00, p01, p10, p11;
};

template <int lane>
void load_grey_lane(const uint8_t* block, std::ptrdiff_t stride, GreyTaps& t) {
  t.p00 = vld1_lane_u8(block, t.p00, lane);
  t.p01 = vld1_lane_u8(block + 1, t.p01, lane);
  t.p10 = vld1_lane_u8(block + stride, t.p10, lane);
  t.p11 = vld1_lane_u8(block + stride + 1, t.p11, lane);
}

GreyTaps load_grey_taps(const uint8_t* src, std::ptrdiff_t stride, const int32_t* tap) {
  GreyTaps t{vdup_n_u8(0), vdup_n_u8(0), vdup_n_u8(0), vdup_n_u8(0)};
  load_grey_lane<0>(src + tap[0], stride, t);
  load_grey_lane<1>(src + tap[1], stride, t);
  load_grey_lane<2>(src + tap[2], stride, t);
  load_grey_lane<3>(src + tap[3], stride, t);
  load_grey_lane<4>(src + tap[4], stride, t);
  load_grey_lane<5>(src + tap[5], stride, t);
  load_grey_lane<6>(src + tap[6], stride, t);
  load_grey_lane<7>(src + tap[7], stride, t);
  return t;
}

}  // namespace

void remap_rgb_scalar(const uint8_t* src, std::ptrdiff_t stride, const int32_t* tap, const uint8_t* frac_x,
                      const uint8_t* frac_y, int n, uint8_t* dst) {
  const std::ptrdiff_t row_bytes = 3 * stride;
  for (int i = 0; i < n; ++i) {
    const uint8_t* top = src + 3 * std::ptrdiff_t{tap[i]};
    const uint8_t* bottom = top + row_bytes;
    for (int c = 0; c < 3; ++c)
      dst[3 * i + c] = bilinear_blend(top[c], top[3 + c], bottom[c], bottom[3 + c], frac_x[i], frac_y[i]);
  }
}

void remap_rgb_neon(const uint8_t* src, std::ptrdiff_t stride, const int32_t* tap, const uint8_t* frac_x,
                    const uint8_t* frac_y, int n, uint8_t* dst) {
  const std::ptrdiff_t row_bytes = 3 * stride;
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    const RgbTaps t = load_rgb_taps(src, row_bytes, tap + i);
    const uint8x8_t fx = vld1_u8(frac_x + i);
    const uint16x8_t fy = vmovl_u8(vld1_u8(frac_y + i));
    uint8x8x3_t out;
    for (int c = 0; c < 3; ++c) out.val[c] = blend8(t.p00.val[c], t.p01.val[c], t.p10.val[c], t.p11.val[c], fx, fy);
    vst3_u8(dst + 3 * i, out);
  }
  remap_rgb_scalar(src, stride, tap + i, frac_x + i, frac_y + i, n - i, dst + 3 * i);
}

void remap_grey_scalar(const uint8_t* src, std::ptrdiff_t stride, const int32_t* tap, const uint8_t* frac_x,
                       const uint8_t* frac_y, int n, uint8_t* dst) {
  for (int i = 0; i < n; ++i) {
    const uint8_t* top = src + tap[i];
    const uint8_t* bottom = top + stride;
    dst[i] = bilinear_blend(top[0], top[1], bottom[0], bottom[1], frac_x[i], frac_y[i]);
  }
}

void remap_grey_neon(const uint8_t* src, std::ptrdiff_t stride, const int32_t* tap, const uint8_t* frac_x,
                     const uint8_t* frac_y, int n, uint8_t* dst) {
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    const GreyTaps t = load_grey_taps(src, stride, tap + i);
    const uint16x8_t fy = vmovl_u8(vld1_u8(frac_y + i));
    vst1_u8(dst + i, blend8(t.p00, t.p01, t.p10, t.p11, vld1_u8(frac_x + i), fy));
  }
  remap_grey_scalar(src, stride, tap + i, frac_x + i, frac_y + i, n - i, dst + i);
}

}  // namespace sh::simd

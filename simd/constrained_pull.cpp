#include "constrained_pull.hpp"

#include <algorithm>
#include <cmath>

#include "neon.hpp"

namespace sh::simd {

void pull_costs_scalar(uint16_t* c, int num, int d0, float target, float weight, float cap, bool keep) {
  for (int k = 0; k < num; ++k) {
    const float pull = std::min(cap, weight * std::abs(static_cast<float>(d0 + k) - target));
    const float cost = (keep ? static_cast<float>(c[k]) : 0.0f) + pull;
    c[k] = static_cast<uint16_t>(std::min(65535.0f, cost + 0.5f));
  }
}

// Eight disparities a step, in the scalar twin's operation order; the conversion
// truncates, as the scalar cast of a non-negative value does.
void pull_costs_neon(uint16_t* c, int num, int d0, float target, float weight, float cap, bool keep) {
  const int body = num / 8 * 8;
  const float32x4_t t = vdupq_n_f32(target), w = vdupq_n_f32(weight), limit = vdupq_n_f32(cap);
  const float32x4_t half = vdupq_n_f32(0.5f), top = vdupq_n_f32(65535.0f);
  const uint16x8_t mask = vdupq_n_u16(keep ? 0xffff : 0);
  const int32x4_t step = vdupq_n_s32(4);
  const int32_t first[4] = {d0, d0 + 1, d0 + 2, d0 + 3};
  int32x4_t d = vld1q_s32(first);
  for (int k = 0; k < body; k += 8) {
    const uint16x8_t kept = vandq_u16(vld1q_u16(c + k), mask);
    const uint32x4_t in[2] = {vmovl_u16(vget_low_u16(kept)), vmovl_u16(vget_high_u16(kept))};
    uint16x4_t out[2];
    for (int h = 0; h < 2; ++h) {
      const float32x4_t pull = vminq_f32(limit, vmulq_f32(w, vabsq_f32(vsubq_f32(vcvtq_f32_s32(d), t))));
      const float32x4_t cost = vaddq_f32(vcvtq_f32_u32(in[h]), pull);
      out[h] = vmovn_u32(vcvtq_u32_f32(vminq_f32(top, vaddq_f32(cost, half))));
      d = vaddq_s32(d, step);
    }
    vst1q_u16(c + k, vcombine_u16(out[0], out[1]));
  }
  pull_costs_scalar(c + body, num - body, d0 + body, target, weight, cap, keep);
}

}  // namespace sh::simd

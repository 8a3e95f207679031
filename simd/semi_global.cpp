#include "semi_global.hpp"

#include <algorithm>

#include "neon.hpp"

namespace sh::simd {
namespace {

// The step for disparities [lo, hi) of num, neighbours read from the whole of prev.
uint16_t step_range(const uint16_t* cost, const uint16_t* prev, int num, int lo, int hi, uint16_t prev_lowest,
                    uint16_t p1, uint16_t p2, uint16_t* out, const uint16_t* sums_in, uint16_t* sums) {
  uint16_t lowest = 0xffff;
  for (int k = lo; k < hi; ++k) {
    int best = std::min(prev[k], static_cast<uint16_t>(prev_lowest + p2));
    if (k > 0) best = std::min(best, prev[k - 1] + p1);
    if (k + 1 < num) best = std::min(best, prev[k + 1] + p1);
    out[k] = static_cast<uint16_t>(cost[k] + best - prev_lowest);
    sums[k] = static_cast<uint16_t>(sums_in[k] + out[k]);
    lowest = std::min(lowest, out[k]);
  }
  return lowest;
}

uint16_t lowest_lane(uint16x8_t v) {
#if defined(__aarch64__) || !(defined(__ARM_NEON) || defined(__ARM_NEON__))
  return vminvq_u16(v);
#else
  uint16x4_t m = vpmin_u16(vget_low_u16(v), vget_high_u16(v));
  m = vpmin_u16(m, m);
  m = vpmin_u16(m, m);
  return vget_lane_u16(m, 0);
#endif
}

}  // namespace

uint16_t sgm_step_scalar(const uint16_t* cost, const uint16_t* prev, int num, uint16_t prev_lowest, uint16_t p1,
                         uint16_t p2, uint16_t* out, const uint16_t* sums_in, uint16_t* sums) {
  return step_range(cost, prev, num, 0, num, prev_lowest, p1, p2, out, sums_in, sums);
}

// Eight disparities a step; a missing neighbour is 0xffff, which the saturating add of
// p1 keeps above every real value (those stay under 2^14).
uint16_t sgm_step_neon(const uint16_t* cost, const uint16_t* prev, int num, uint16_t prev_lowest, uint16_t p1,
                       uint16_t p2, uint16_t* out, const uint16_t* sums_in, uint16_t* sums) {
  const int body = num / 8 * 8;
  const uint16x8_t none = vdupq_n_u16(0xffff), pen1 = vdupq_n_u16(p1);
  const uint16x8_t base = vdupq_n_u16(prev_lowest);
  const uint16x8_t jump = vdupq_n_u16(static_cast<uint16_t>(prev_lowest + p2));
  uint16x8_t lowest = none, before = none;
  uint16x8_t here = body > 0 ? vld1q_u16(prev) : none;
  for (int k = 0; k < body; k += 8) {
    const uint16x8_t after = k + 8 < body ? vld1q_u16(prev + k + 8) : k + 8 < num ? vdupq_n_u16(prev[k + 8]) : none;
    const uint16x8_t below = vextq_u16(before, here, 7), above = vextq_u16(here, after, 1);
    const uint16x8_t step = vqaddq_u16(vminq_u16(below, above), pen1);
    const uint16x8_t best = vminq_u16(vminq_u16(here, jump), step);
    const uint16x8_t value = vaddq_u16(vld1q_u16(cost + k), vsubq_u16(best, base));
    vst1q_u16(out + k, value);
    vst1q_u16(sums + k, vaddq_u16(vld1q_u16(sums_in + k), value));
    lowest = vminq_u16(lowest, value);
    before = here;
    here = after;
  }
  return std::min(lowest_lane(lowest), step_range(cost, prev, num, body, num, prev_lowest, p1, p2, out, sums_in, sums));
}

uint16_t sgm_start_scalar(const uint16_t* cost, int num, uint16_t* out, const uint16_t* sums_in, uint16_t* sums) {
  uint16_t lowest = 0xffff;
  for (int k = 0; k < num; ++k) {
    out[k] = cost[k];
    sums[k] = static_cast<uint16_t>(sums_in[k] + cost[k]);
    lowest = std::min(lowest, cost[k]);
  }
  return lowest;
}

uint16_t sgm_start_neon(const uint16_t* cost, int num, uint16_t* out, const uint16_t* sums_in, uint16_t* sums) {
  const int body = num / 8 * 8;
  uint16x8_t lowest = vdupq_n_u16(0xffff);
  for (int k = 0; k < body; k += 8) {
    const uint16x8_t c = vld1q_u16(cost + k);
    vst1q_u16(out + k, c);
    vst1q_u16(sums + k, vaddq_u16(vld1q_u16(sums_in + k), c));
    lowest = vminq_u16(lowest, c);
  }
  return std::min(lowest_lane(lowest),
                  sgm_start_scalar(cost + body, num - body, out + body, sums_in + body, sums + body));
}

void add_capped_scalar(const uint16_t* costs, std::size_t n, uint16_t cap, uint16_t* sums) {
  for (std::size_t i = 0; i < n; ++i) sums[i] = static_cast<uint16_t>(sums[i] + std::min(costs[i], cap));
}

void add_capped_neon(const uint16_t* costs, std::size_t n, uint16_t cap, uint16_t* sums) {
  const std::size_t body = n / 8 * 8;
  const uint16x8_t top = vdupq_n_u16(cap);
  for (std::size_t i = 0; i < body; i += 8)
    vst1q_u16(sums + i, vaddq_u16(vld1q_u16(sums + i), vminq_u16(vld1q_u16(costs + i), top)));
  add_capped_scalar(costs + body, n - body, cap, sums + body);
}

void copy_capped_scalar(const uint16_t* costs, std::size_t n, uint16_t cap, uint16_t* out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = std::min(costs[i], cap);
}

void copy_capped_neon(const uint16_t* costs, std::size_t n, uint16_t cap, uint16_t* out) {
  const std::size_t body = n / 8 * 8;
  const uint16x8_t top = vdupq_n_u16(cap);
  for (std::size_t i = 0; i < body; i += 8) vst1q_u16(out + i, vminq_u16(vld1q_u16(costs + i), top));
  copy_capped_scalar(costs + body, n - body, cap, out + body);
}

void widen_to_float_scalar(const uint16_t* in, std::size_t n, float* out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(in[i]);
}

void widen_to_float_neon(const uint16_t* in, std::size_t n, float* out) {
  const std::size_t body = n / 8 * 8;
  for (std::size_t i = 0; i < body; i += 8) {
    const uint16x8_t v = vld1q_u16(in + i);
    vst1q_f32(out + i, vcvtq_f32_u32(vmovl_u16(vget_low_u16(v))));
    vst1q_f32(out + i + 4, vcvtq_f32_u32(vmovl_u16(vget_high_u16(v))));
  }
  widen_to_float_scalar(in + body, n - body, out + body);
}

}  // namespace sh::simd

#pragma once
// One include for NEON intrinsics: the real ones on ARM, SIMDe's translation elsewhere.
#if defined(__ARM_NEON) || defined(__ARM_NEON__)
#include <arm_neon.h>
#else
#define SIMDE_ENABLE_NATIVE_ALIASES
// The kernels never see NaNs or out-of-range conversions: let SIMDe skip the fix-ups that
// give x86 ARM's semantics for them (vminq_f32 would cost four ops instead of one).
#define SIMDE_FAST_NANS
#define SIMDE_FAST_CONVERSION_RANGE
#include <simde/arm/neon.h>
#endif

namespace sh::simd {

// Pairwise byte add of a then b (AArch64 ADDP); ARMv7 only has the 64-bit form.
inline uint8x16_t pairwise_add(uint8x16_t a, uint8x16_t b) {
#if defined(__aarch64__) || !(defined(__ARM_NEON) || defined(__ARM_NEON__))
  return vpaddq_u8(a, b);
#else
  return vcombine_u8(vpadd_u8(vget_low_u8(a), vget_high_u8(a)), vpadd_u8(vget_low_u8(b), vget_high_u8(b)));
#endif
}

// One RGB pixel into lane `lane` of three planes (ARM's LD3 by lane); SIMDe 0.7 has no
// vld3_lane_u8, so elsewhere it is three byte loads.
template <int lane>
inline uint8x8x3_t load_rgb_lane(const uint8_t* pixel, uint8x8x3_t planes) {
#if defined(__ARM_NEON) || defined(__ARM_NEON__)
  return vld3_lane_u8(pixel, planes, lane);
#else
  planes.val[0] = vld1_lane_u8(pixel, planes.val[0], lane);
  planes.val[1] = vld1_lane_u8(pixel + 1, planes.val[1], lane);
  planes.val[2] = vld1_lane_u8(pixel + 2, planes.val[2], lane);
  return planes;
#endif
}

// a / b per lane, rounded as the scalar division is: AArch64's FDIV, SSE's DIVPS under
// SIMDe (0.7 has no vdivq_f32). ARMv7 NEON has no divide and its reciprocal estimate
// would not match a scalar twin, so there the lanes go through VFP one by one.
inline float32x4_t divide(float32x4_t a, float32x4_t b) {
#if defined(__aarch64__)
  return vdivq_f32(a, b);
#elif defined(SIMDE_X86_SSE_NATIVE)
  return simde_float32x4_from_m128(_mm_div_ps(simde_float32x4_to_m128(a), simde_float32x4_to_m128(b)));
#else
  float q[4], d[4];
  vst1q_f32(q, a);
  vst1q_f32(d, b);
  for (int l = 0; l < 4; ++l) q[l] /= d[l];
  return vld1q_f32(q);
#endif
}

}  // namespace sh::simd

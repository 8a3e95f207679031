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
  return vcombine_u8(vpadd_u8(vget_low_u8(a), vget_high_u8(a)),
                     vpadd_u8(vget_low_u8(b), vget_high_u8(b)));
#endif
}

}  // namespace sh::simd

#pragma once
#include <cstdint>

namespace sh::simd {

// The constrained stereo's pull of one pixel's costs c[0, num) towards a target disparity:
// c[k] <- (keep ? c[k] : 0) + min(cap, weight |d0 + k - target|), rounded to the nearest
// integer and saturated at 65535.
void pull_costs_neon(uint16_t* c, int num, int d0, float target, float weight, float cap, bool keep);
void pull_costs_scalar(uint16_t* c, int num, int d0, float target, float weight, float cap, bool keep);

}  // namespace sh::simd

#pragma once
#include <cstddef>
#include <cstdint>

namespace sh::simd {

// Semi-global aggregation's kernels over 16-bit costs. Sums wrap at 16 bits: the caller
// bounds costs and penalties so that none does.

// One step of a path at one pixel, from the previous pixel's path values prev[0, num)
// (their minimum prev_lowest) to this pixel's:
//   out[k] = cost[k] + min(prev[k], prev[k - 1] + p1, prev[k + 1] + p1, prev_lowest + p2) - prev_lowest,
// the neighbours only where they exist. Writes sums_in + out to sums and returns min
// over out. sums_in is sums itself (adding in place) or does not overlap it (one
// pixel's zeros, for the first path, which writes the sums).
uint16_t sgm_step_neon(const uint16_t* cost, const uint16_t* prev, int num, uint16_t prev_lowest, uint16_t p1,
                       uint16_t p2, uint16_t* out, const uint16_t* sums_in, uint16_t* sums);
uint16_t sgm_step_scalar(const uint16_t* cost, const uint16_t* prev, int num, uint16_t prev_lowest, uint16_t p1,
                         uint16_t p2, uint16_t* out, const uint16_t* sums_in, uint16_t* sums);

// A path's first pixel: out = cost, sums = sums_in + cost; returns min over cost.
uint16_t sgm_start_neon(const uint16_t* cost, int num, uint16_t* out, const uint16_t* sums_in, uint16_t* sums);
uint16_t sgm_start_scalar(const uint16_t* cost, int num, uint16_t* out, const uint16_t* sums_in, uint16_t* sums);

// sums[i] += min(costs[i], cap).
void add_capped_neon(const uint16_t* costs, std::size_t n, uint16_t cap, uint16_t* sums);
void add_capped_scalar(const uint16_t* costs, std::size_t n, uint16_t cap, uint16_t* sums);

// out[i] = min(costs[i], cap): the first term of a sum, written rather than added to zeros.
void copy_capped_neon(const uint16_t* costs, std::size_t n, uint16_t cap, uint16_t* out);
void copy_capped_scalar(const uint16_t* costs, std::size_t n, uint16_t cap, uint16_t* out);

// out[i] = in[i], as float.
void widen_to_float_neon(const uint16_t* in, std::size_t n, float* out);
void widen_to_float_scalar(const uint16_t* in, std::size_t n, float* out);

}  // namespace sh::simd

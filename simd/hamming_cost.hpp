#pragma once
#include <cstdint>

namespace sh::simd {

// Hamming matching cost of one row for disparities d = dmin + k, k in [0, num), num a
// multiple of 16, at the n left columns x0, x0 + step, ... Output: out[i * num + k] for
// column x0 + i * step.
// `right_rev[i]` holds the right census word of column width - 1 - i; it must be readable
// for i in [dmin, width - 1 + dmin + num - 1] (pad it where that leaves [0, width)).
// Where the right column x - d falls outside the image the cost is `invalid_cost`.
void hamming_cost_row_u32_neon(const uint32_t* left, const uint32_t* right_rev, int width, int x0, int step, int n,
                               int dmin, int num, uint16_t invalid_cost, uint16_t* out);
void hamming_cost_row_u32_scalar(const uint32_t* left, const uint32_t* right_rev, int width, int x0, int step, int n,
                                 int dmin, int num, uint16_t invalid_cost, uint16_t* out);
void hamming_cost_row_u64_neon(const uint64_t* left, const uint64_t* right_rev, int width, int x0, int step, int n,
                               int dmin, int num, uint16_t invalid_cost, uint16_t* out);
void hamming_cost_row_u64_scalar(const uint64_t* left, const uint64_t* right_rev, int width, int x0, int step, int n,
                                 int dmin, int num, uint16_t invalid_cost, uint16_t* out);

}  // namespace sh::simd

namespace sh::simd {

// The kernel the pipeline uses. SSE has no byte popcount, so through SIMDe vcntq_u8 costs
// about six x86 ops where the scalar twin's POPCNT costs one: off ARM the twin is faster.
#if defined(__ARM_NEON) || defined(__ARM_NEON__)
inline constexpr auto hamming_cost_row_u32 = hamming_cost_row_u32_neon;
inline constexpr auto hamming_cost_row_u64 = hamming_cost_row_u64_neon;
#else
inline constexpr auto hamming_cost_row_u32 = hamming_cost_row_u32_scalar;
inline constexpr auto hamming_cost_row_u64 = hamming_cost_row_u64_scalar;
#endif

}  // namespace sh::simd

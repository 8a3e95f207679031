#pragma once
#include <cstdint>

namespace sh::simd {

// Winner-take-all over `n` columns of `num` aggregated costs (layout i * num + k, num a
// multiple of 8), for both views in one pass.
//
// Left: best_k: first k of the minimum; best: that cost; second: the minimum over
// |k - best_k| >= 2 (the best competing match, not the flank of the same valley), or
// +infinity when there is none.

//
// Right, from the left volume: the left column i and slot k meet the right pixel whose key
// sits at keys[-i + k] (keys points at the slot of i = 0, k = 0). A key is the cost's float
// bits (negative costs count as 0) with the low 8 bits replaced by k, so one unsigned
// minimum keeps the best cost and its slot; costs closer than 2^-15 relative tie and the
// smaller k wins. num <= 256; start keys at kNoRightMatch.
constexpr uint32_t kNoRightMatch = 0xffffffffu;
void wta_neon(const float* q, int n, int num, int16_t* best_k, float* best, float* second, uint32_t* keys);
void wta_scalar(const float* q, int n, int num, int16_t* best_k, float* best, float* second, uint32_t* keys);

// The first k of the minimum of c[0, len), len >= 1: the left view's winner alone, over
// the disparities whose match lies in the image.
int first_min_index_neon(const float* c, int len);
int first_min_index_scalar(const float* c, int len);

// The sum of c[0, len), len >= 0. The two sum in different orders: equal within float
// rounding, not bit for bit.
float sum_neon(const float* c, int len);
float sum_scalar(const float* c, int len);

// The scalar twin's two halves.
void wta_row_scalar(const float* q, int n, int num, int16_t* best_k, float* best, float* second);
void wta_right_update_scalar(const float* q, int n, int num, uint32_t* keys);

}  // namespace sh::simd

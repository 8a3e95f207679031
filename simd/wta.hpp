#pragma once
#include <cstdint>

namespace sh::simd {

// Winner-take-all over `n` columns of `num` aggregated costs (layout i * num + k, num a
// multiple of 4). best_k: first k of the minimum; best: that cost; second: the minimum over
// |k - best_k| >= 2 (the best competing match, not the flank of the same valley), or
// +infinity when there is none. num is a multiple of 8.
void wta_row_neon(const float* q, int n, int num, int16_t* best_k, float* best, float* second);
void wta_row_scalar(const float* q, int n, int num, int16_t* best_k, float* best, float* second);

// Right-view winner-take-all from the left volume: the left column i and slot k meet the
// right pixel whose slot in `best`/`best_k` is base - i + k, where base is that slot for
// i = 0, k = 0. Keeps the first minimum in the fixed visiting order of the kernels.
void wta_right_update_neon(const float* q, int n, int num, float* best, int32_t* best_k);
void wta_right_update_scalar(const float* q, int n, int num, float* best, int32_t* best_k);

}  // namespace sh::simd

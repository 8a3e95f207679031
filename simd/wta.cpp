#include "wta.hpp"

#include <cstddef>
#include <limits>

#include "neon.hpp"

namespace sh::simd {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// Columns are visited in four interleaved passes so that consecutive updates of the right
// row never touch overlapping slots (no store-to-load stalls).
constexpr int kPhases = 4;

}  // namespace

void wta_row_scalar(float* q, int n, int num, int16_t* best_k, float* best, float* second) {
  for (int i = 0; i < n; ++i) {
    const float* c = q + static_cast<std::ptrdiff_t>(i) * num;
    int kb = 0;
    for (int k = 1; k < num; ++k)
      if (c[k] < c[kb]) kb = k;
    float s = kInf;
    for (int k = 0; k < num; ++k)
      if (k < kb - 1 || k > kb + 1) s = c[k] < s ? c[k] : s;
    best_k[i] = static_cast<int16_t>(kb);
    best[i] = c[kb];
    second[i] = s;
  }
}

namespace {

inline float row_min(const float* c, int num) {
  float32x4_t m0 = vld1q_f32(c), m1 = vld1q_f32(c + 4);
  for (int k = 8; k < num; k += 8) {
    m0 = vminq_f32(m0, vld1q_f32(c + k));
    m1 = vminq_f32(m1, vld1q_f32(c + k + 4));
  }
  float lanes[4];
  vst1q_f32(lanes, vminq_f32(m0, m1));
  const float a = lanes[0] < lanes[1] ? lanes[0] : lanes[1];
  const float b = lanes[2] < lanes[3] ? lanes[2] : lanes[3];
  return a < b ? a : b;
}

}  // namespace

// Minimum by a plain min tree, then its first index by a scan; the second best is the
// minimum again with the winner's flanks set to +inf for the moment.
void wta_row_neon(float* q, int n, int num, int16_t* best_k, float* best, float* second) {
  for (int i = 0; i < n; ++i) {
    float* c = q + static_cast<std::ptrdiff_t>(i) * num;
    const float m = row_min(c, num);
    int kb = 0;
    while (kb < num - 1 && c[kb] != m) ++kb;
    const int lo = kb > 0 ? kb - 1 : 0, hi = kb < num - 1 ? kb + 1 : num - 1;
    float saved[3];
    for (int k = lo; k <= hi; ++k) {
      saved[k - lo] = c[k];
      c[k] = kInf;
    }
    second[i] = row_min(c, num);
    for (int k = lo; k <= hi; ++k) c[k] = saved[k - lo];
    best_k[i] = static_cast<int16_t>(kb);
    best[i] = m;
  }
}

void wta_right_update_scalar(const float* q, int n, int num, float* best, int32_t* best_k) {
  for (int phase = 0; phase < kPhases; ++phase)
    for (int i = phase; i < n; i += kPhases) {
      const float* c = q + static_cast<std::ptrdiff_t>(i) * num;
      float* b = best - i;
      int32_t* bk = best_k - i;
      for (int k = 0; k < num; ++k)
        if (c[k] < b[k]) {
          b[k] = c[k];
          bk[k] = k;
        }
    }
}

void wta_right_update_neon(const float* q, int n, int num, float* best, int32_t* best_k) {
  const int32_t lane_k[4] = {0, 1, 2, 3};
  const int32x4_t k0 = vld1q_s32(lane_k);
  for (int phase = 0; phase < kPhases; ++phase)
    for (int i = phase; i < n; i += kPhases) {
      const float* c = q + static_cast<std::ptrdiff_t>(i) * num;
      float* b = best - i;
      int32_t* bk = best_k - i;
      int32x4_t kv = k0;
      for (int k = 0; k < num; k += 4) {
        const float32x4_t v = vld1q_f32(c + k);
        const float32x4_t old = vld1q_f32(b + k);
        const uint32x4_t lower = vcltq_f32(v, old);
        vst1q_f32(b + k, vbslq_f32(lower, v, old));
        vst1q_s32(bk + k, vbslq_s32(lower, kv, vld1q_s32(bk + k)));
        kv = vaddq_s32(kv, vdupq_n_s32(4));
      }
    }
}

}  // namespace sh::simd

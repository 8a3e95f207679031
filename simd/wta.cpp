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

void wta_row_scalar(const float* q, int n, int num, int16_t* best_k, float* best, float* second) {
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

inline float lane_min(float32x4_t v) {
  float l[4];
  vst1q_f32(l, v);
  const float a = l[0] < l[1] ? l[0] : l[1];
  const float b = l[2] < l[3] ? l[2] : l[3];
  return a < b ? a : b;
}

inline bool any_lane(uint32x4_t v) {
#if defined(__aarch64__) || !(defined(__ARM_NEON) || defined(__ARM_NEON__))
  return vmaxvq_u32(v) != 0;
#else
  const uint32x2_t m = vpmax_u32(vget_low_u32(v), vget_high_u32(v));
  return vget_lane_u32(vpmax_u32(m, m), 0) != 0;
#endif
}

// Minimum of c[begin, end): scalar up to a multiple of 4, then vectors, then scalar.
inline float range_min(const float* c, int begin, int end) {
  float m = kInf;
  int k = begin;
  for (; k < end && (k & 3); ++k) m = c[k] < m ? c[k] : m;
  if (k + 4 <= end) {
    float32x4_t v = vld1q_f32(c + k);
    for (k += 4; k + 4 <= end; k += 4) v = vminq_f32(v, vld1q_f32(c + k));
    const float lm = lane_min(v);
    m = lm < m ? lm : m;
  }
  for (; k < end; ++k) m = c[k] < m ? c[k] : m;
  return m;
}

// First index holding m, four slots at a time.
inline int first_index_of(const float* c, int num, float m) {
  const float32x4_t mv = vdupq_n_f32(m);
  int k = 0;
  while (k + 4 < num && !any_lane(vceqq_f32(vld1q_f32(c + k), mv))) k += 4;
  while (k < num - 1 && c[k] != m) ++k;
  return k;
}

}  // namespace

// Minimum by a min tree, its first index by a vector search, then the second best as the
// minimum on either side of the winner's flanks.
void wta_row_neon(const float* q, int n, int num, int16_t* best_k, float* best, float* second) {
  for (int i = 0; i < n; ++i) {
    const float* c = q + static_cast<std::ptrdiff_t>(i) * num;
    float32x4_t m0 = vld1q_f32(c), m1 = vld1q_f32(c + 4);
    for (int k = 8; k < num; k += 8) {
      m0 = vminq_f32(m0, vld1q_f32(c + k));
      m1 = vminq_f32(m1, vld1q_f32(c + k + 4));
    }
    const float m = lane_min(vminq_f32(m0, m1));
    const int kb = first_index_of(c, num, m);
    const float below = range_min(c, 0, kb - 1), above = range_min(c, kb + 2, num);
    best_k[i] = static_cast<int16_t>(kb);
    best[i] = m;
    second[i] = below < above ? below : above;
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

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

void wta_row_neon(const float* q, int n, int num, int16_t* best_k, float* best, float* second) {
  const int32x4_t step = vdupq_n_s32(4);
  const int32_t lane_k[4] = {0, 1, 2, 3};
  for (int i = 0; i < n; ++i) {
    const float* c = q + static_cast<std::ptrdiff_t>(i) * num;
    float32x4_t bv = vld1q_f32(c);
    int32x4_t kv = vld1q_s32(lane_k);
    int32x4_t bk = kv;
    for (int k = 4; k < num; k += 4) {
      kv = vaddq_s32(kv, step);
      const float32x4_t v = vld1q_f32(c + k);
      const uint32x4_t lower = vcltq_f32(v, bv);
      bv = vbslq_f32(lower, v, bv);
      bk = vbslq_s32(lower, kv, bk);
    }
    float b[4];
    int32_t kk[4];
    vst1q_f32(b, bv);
    vst1q_s32(kk, bk);
    int lane = 0;
    for (int l = 1; l < 4; ++l)
      if (b[l] < b[lane] || (b[l] == b[lane] && kk[l] < kk[lane])) lane = l;
    const int kb = kk[lane];

    const int32x4_t kbv = vdupq_n_s32(kb);
    const uint32x4_t one = vdupq_n_u32(1);
    const float32x4_t inf = vdupq_n_f32(kInf);
    float32x4_t sv = inf;
    kv = vld1q_s32(lane_k);
    for (int k = 0; k < num; k += 4) {
      const uint32x4_t flank = vcleq_u32(vreinterpretq_u32_s32(vabdq_s32(kv, kbv)), one);
      sv = vminq_f32(sv, vbslq_f32(flank, inf, vld1q_f32(c + k)));
      kv = vaddq_s32(kv, step);
    }
    float s[4];
    vst1q_f32(s, sv);
    float s_min = s[0];
    for (int l = 1; l < 4; ++l) s_min = s[l] < s_min ? s[l] : s_min;
    best_k[i] = static_cast<int16_t>(kb);
    best[i] = b[lane];
    second[i] = s_min;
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

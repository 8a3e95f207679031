#include "wta.hpp"

#include <cstddef>
#include <cstring>
#include <limits>

#include "neon.hpp"

namespace sh::simd {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// Columns are visited in four interleaved passes so that consecutive updates of the right
// row never touch overlapping slots (no store-to-load stalls).
constexpr int kPhases = 4;

}  // namespace

float sum_scalar(const float* c, int len) {
  float s = 0;
  for (int k = 0; k < len; ++k) s += c[k];
  return s;
}

int first_min_index_scalar(const float* c, int len) {
  int kb = 0;
  for (int k = 1; k < len; ++k)
    if (c[k] < c[kb]) kb = k;
  return kb;
}

void wta_row_scalar(const float* q, int n, int num, int16_t* best_k, float* best, float* second) {
  for (int i = 0; i < n; ++i) {
    const float* c = q + static_cast<std::ptrdiff_t>(i) * num;
    const int kb = first_min_index_scalar(c, num);
    float s = kInf;
    for (int k = 0; k < num; ++k)
      if (k < kb - 1 || k > kb + 1) s = c[k] < s ? c[k] : s;
    best_k[i] = static_cast<int16_t>(kb);
    best[i] = c[kb];
    second[i] = s;
  }
}

void wta_right_update_scalar(const float* q, int n, int num, uint32_t* keys) {
  for (int i = 0; i < n; ++i) {
    const float* c = q + static_cast<std::ptrdiff_t>(i) * num;
    uint32_t* key = keys - i;
    for (int k = 0; k < num; ++k) {
      const float v = c[k] > 0.0f ? c[k] : 0.0f;
      uint32_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      const uint32_t candidate = (bits & ~0xffu) | static_cast<uint32_t>(k);
      key[k] = candidate < key[k] ? candidate : key[k];
    }
  }
}

void wta_scalar(const float* q, int n, int num, int16_t* best_k, float* best, float* second, uint32_t* keys) {
  wta_row_scalar(q, n, num, best_k, best, second);
  wta_right_update_scalar(q, n, num, keys);
}

// One pass over each column's costs for both views. Left: per lane (k mod 8: two vectors,
// two short dependency chains) the best and the second best value, no indices in the loop;
// the first index of the minimum is then searched in the lanes that hold it. The winner's
// flanks k1 - 1, k1, k1 + 1 fall in three different lanes: a flank lane whose best sits on
// the flank offers its second best to M2, every other lane its best. Right: the key minimum.
void wta_neon(const float* q, int n, int num, int16_t* best_k, float* best, float* second, uint32_t* keys) {
  const uint32_t lane_k[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  const uint32x4_t step = vdupq_n_u32(8), high = vdupq_n_u32(~0xffu);
  const float32x4_t zero = vdupq_n_f32(0.0f);
  for (int phase = 0; phase < kPhases; ++phase)
    for (int i = phase; i < n; i += kPhases) {
      const float* c = q + static_cast<std::ptrdiff_t>(i) * num;
      uint32_t* key = keys - i;
      float32x4_t b1[2], b2[2];
      uint32x4_t kv[2];
      for (int h = 0; h < 2; ++h) {
        b1[h] = vdupq_n_f32(kInf);
        b2[h] = vdupq_n_f32(kInf);
        kv[h] = vld1q_u32(lane_k + 4 * h);
      }
      for (int k = 0; k < num; k += 8)
        for (int h = 0; h < 2; ++h) {
          const float32x4_t v = vld1q_f32(c + k + 4 * h);
          b2[h] = vminq_f32(b2[h], vmaxq_f32(b1[h], v));  // the old best when v beats it
          b1[h] = vminq_f32(b1[h], v);
          const uint32x4_t bits = vreinterpretq_u32_f32(vmaxq_f32(v, zero));
          uint32_t* slot = key + k + 4 * h;
          vst1q_u32(slot, vminq_u32(vld1q_u32(slot), vorrq_u32(vandq_u32(bits, high), kv[h])));
          kv[h] = vaddq_u32(kv[h], step);
        }
      float v1[8], v2[8];
      for (int h = 0; h < 2; ++h) {
        vst1q_f32(v1 + 4 * h, b1[h]);
        vst1q_f32(v2 + 4 * h, b2[h]);
      }
      float m1 = v1[0];
      for (int l = 1; l < 8; ++l) m1 = v1[l] < m1 ? v1[l] : m1;
      int kb = num;
      for (int l = 0; l < 8; ++l) {
        if (v1[l] != m1) continue;
        int k = l;
        while (c[k] != m1) k += 8;
        kb = k < kb ? k : kb;
      }
      float offer[8];
      for (int l = 0; l < 8; ++l) offer[l] = v1[l];
      for (int f = kb - 1; f <= kb + 1; ++f)
        if (f >= 0 && f < num && c[f] == v1[f & 7]) offer[f & 7] = v2[f & 7];
      float m2 = offer[0];
      for (int l = 1; l < 8; ++l) m2 = offer[l] < m2 ? offer[l] : m2;
      best_k[i] = static_cast<int16_t>(kb);
      best[i] = m1;
      second[i] = m2;
    }
}

// Per lane (k mod 16: four vectors, four short dependency chains) the minimum, no indices
// in the loop; then the first index of the minimum in the lanes that hold it; then the
// scalar tail past the last whole block, which only a strictly smaller cost takes.
int first_min_index_neon(const float* c, int len) {
  constexpr int kLanes = 16;
  const int body = len / kLanes * kLanes;
  if (body == 0) return first_min_index_scalar(c, len);
  float32x4_t b[4];
  for (int h = 0; h < 4; ++h) b[h] = vld1q_f32(c + 4 * h);
  for (int k = kLanes; k < body; k += kLanes)
    for (int h = 0; h < 4; ++h) b[h] = vminq_f32(b[h], vld1q_f32(c + k + 4 * h));
  float v[kLanes];
  for (int h = 0; h < 4; ++h) vst1q_f32(v + 4 * h, b[h]);
  float m1 = v[0];
  for (int l = 1; l < kLanes; ++l) m1 = v[l] < m1 ? v[l] : m1;
  int kb = body;
  for (int l = 0; l < kLanes; ++l) {
    if (v[l] != m1) continue;
    for (int k = l; k < kb; k += kLanes)
      if (c[k] == m1) {
        kb = k;
        break;
      }
  }
  if (kb == body) return first_min_index_scalar(c, len);  // a NaN, or a flushed denormal (ARMv7)
  for (int k = body; k < len; ++k)
    if (c[k] < c[kb]) kb = k;
  return kb;
}

// Four accumulators, so the adds do not wait on each other.
float sum_neon(const float* c, int len) {
  constexpr int kLanes = 16;
  const int body = len / kLanes * kLanes;
  float32x4_t a[4];
  for (auto& v : a) v = vdupq_n_f32(0.0f);
  for (int k = 0; k < body; k += kLanes)
    for (int h = 0; h < 4; ++h) a[h] = vaddq_f32(a[h], vld1q_f32(c + k + 4 * h));
  const float32x4_t total = vaddq_f32(vaddq_f32(a[0], a[1]), vaddq_f32(a[2], a[3]));
  float lanes[4];
  vst1q_f32(lanes, total);
  return (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + sum_scalar(c + body, len - body);
}

}  // namespace sh::simd

#include "hamming_cost.hpp"

#include <algorithm>

#include "neon.hpp"

namespace sh::simd {
namespace {

// Valid k for left column x: 0 <= x - dmin - k <= width - 1.
inline void mark_invalid(int width, int x, int dmin, int num, uint16_t invalid_cost, uint16_t* costs) {
  const int k_last = x - dmin;                 // right column 0
  const int k_first = x - dmin - (width - 1);  // right column width - 1
  for (int k = std::max(0, k_last + 1); k < num; ++k) costs[k] = invalid_cost;
  for (int k = 0; k < std::min(num, k_first); ++k) costs[k] = invalid_cost;
}

inline bool has_invalid(int width, int x, int dmin, int num) {
  return x - dmin - (num - 1) < 0 || x - dmin > width - 1;
}

template <typename Word>
void cost_row_scalar(const Word* left, const Word* right_rev, int width, int x0, int step, int n, int dmin, int num,
                     uint16_t invalid_cost, uint16_t* out) {
  for (int i = 0; i < n; ++i) {
    const int x = x0 + i * step;
    const Word l = left[x];
    const Word* r = right_rev + (width - 1 - x + dmin);
    uint16_t* c = out + static_cast<std::ptrdiff_t>(i) * num;
    // Unrolled: on x86 this twin is the production kernel (see hamming_cost.hpp).
#pragma GCC unroll 8
    for (int k = 0; k < num; ++k) c[k] = static_cast<uint16_t>(__builtin_popcountll(l ^ r[k]));
    if (has_invalid(width, x, dmin, num)) mark_invalid(width, x, dmin, num, invalid_cost, c);
  }
}

inline void store_widened(uint16_t* c, uint8x16_t counts) {
  vst1q_u16(c, vmovl_u8(vget_low_u8(counts)));
  vst1q_u16(c + 8, vmovl_u8(vget_high_u8(counts)));
}

}  // namespace

void hamming_cost_row_u32_scalar(const uint32_t* left, const uint32_t* right_rev, int width, int x0, int step, int n,
                                 int dmin, int num, uint16_t invalid_cost, uint16_t* out) {
  cost_row_scalar(left, right_rev, width, x0, step, n, dmin, num, invalid_cost, out);
}

void hamming_cost_row_u64_scalar(const uint64_t* left, const uint64_t* right_rev, int width, int x0, int step, int n,
                                 int dmin, int num, uint16_t invalid_cost, uint16_t* out) {
  cost_row_scalar(left, right_rev, width, x0, step, n, dmin, num, invalid_cost, out);
}

void hamming_cost_row_u32_neon(const uint32_t* left, const uint32_t* right_rev, int width, int x0, int step, int n,
                               int dmin, int num, uint16_t invalid_cost, uint16_t* out) {
  for (int i = 0; i < n; ++i) {
    const int x = x0 + i * step;
    const uint8x16_t l = vreinterpretq_u8_u32(vdupq_n_u32(left[x]));
    const uint32_t* r = right_rev + (width - 1 - x + dmin);
    uint16_t* c = out + static_cast<std::ptrdiff_t>(i) * num;
    for (int k = 0; k < num; k += 16) {
      uint8x16_t cnt[4];
      for (int v = 0; v < 4; ++v) cnt[v] = vcntq_u8(veorq_u8(l, vreinterpretq_u8_u32(vld1q_u32(r + k + 4 * v))));
      // Byte counts of 4 words per vector -> one byte per disparity.
      const uint8x16_t s = pairwise_add(pairwise_add(cnt[0], cnt[1]), pairwise_add(cnt[2], cnt[3]));
      store_widened(c + k, s);
    }
    if (has_invalid(width, x, dmin, num)) mark_invalid(width, x, dmin, num, invalid_cost, c);
  }
}

void hamming_cost_row_u64_neon(const uint64_t* left, const uint64_t* right_rev, int width, int x0, int step, int n,
                               int dmin, int num, uint16_t invalid_cost, uint16_t* out) {
  for (int i = 0; i < n; ++i) {
    const int x = x0 + i * step;
    const uint8x16_t l = vreinterpretq_u8_u64(vdupq_n_u64(left[x]));
    const uint64_t* r = right_rev + (width - 1 - x + dmin);
    uint16_t* c = out + static_cast<std::ptrdiff_t>(i) * num;
    for (int k = 0; k < num; k += 16) {
      uint8x16_t cnt[8];
      for (int v = 0; v < 8; ++v) cnt[v] = vcntq_u8(veorq_u8(l, vreinterpretq_u8_u64(vld1q_u64(r + k + 2 * v))));
      const uint8x16_t q0 = pairwise_add(pairwise_add(cnt[0], cnt[1]), pairwise_add(cnt[2], cnt[3]));
      const uint8x16_t q1 = pairwise_add(pairwise_add(cnt[4], cnt[5]), pairwise_add(cnt[6], cnt[7]));
      store_widened(c + k, pairwise_add(q0, q1));
    }
    if (has_invalid(width, x, dmin, num)) mark_invalid(width, x, dmin, num, invalid_cost, c);
  }
}

}  // namespace sh::simd

#include "census.hpp"

#include "neon.hpp"

namespace sh::simd {
namespace {

constexpr int kLanes = 16;

// Gathers the comparison bits of 16 pixels into byte planes: plane[b / 8] bit (b % 8).
template <int Planes>
inline void census_planes(const uint8_t* src, std::ptrdiff_t stride, int x, int win_w, int win_h,
                          uint8x16_t (&plane)[Planes]) {
  const int rx = win_w / 2;
  const int ry = win_h / 2;
  const uint8x16_t centre = vld1q_u8(src + x);
  for (auto& p : plane) p = vdupq_n_u8(0);
  int bit = 0;
  for (int dy = -ry; dy <= ry; ++dy) {
    const uint8_t* row = src + dy * stride + x;
    for (int dx = -rx; dx <= rx; ++dx) {
      if (dy == 0 && dx == 0) continue;
      const uint8x16_t darker = vcltq_u8(vld1q_u8(row + dx), centre);
      const uint8x16_t weight = vdupq_n_u8(static_cast<uint8_t>(1u << (bit & 7)));
      plane[bit >> 3] = vorrq_u8(plane[bit >> 3], vandq_u8(darker, weight));
      ++bit;
    }
  }
}

template <typename Word>
Word census_pixel(const uint8_t* src, std::ptrdiff_t stride, int x, int win_w, int win_h) {
  const int rx = win_w / 2;
  const int ry = win_h / 2;
  const uint8_t centre = src[x];
  Word word = 0;
  int bit = 0;
  for (int dy = -ry; dy <= ry; ++dy) {
    for (int dx = -rx; dx <= rx; ++dx) {
      if (dy == 0 && dx == 0) continue;
      if (src[dy * stride + x + dx] < centre) word |= Word{1} << bit;
      ++bit;
    }
  }
  return word;
}

template <typename Word>
void census_row_scalar(const uint8_t* src, std::ptrdiff_t stride, int width, int win_w, int win_h, Word* out) {
  for (int x = 0; x < width; ++x) out[x] = census_pixel<Word>(src, stride, x, win_w, win_h);
}

// Vector body over 16 pixels; the last block overlaps the previous one instead of a
// scalar tail (the transform is a pure function of the input, so rewriting is harmless).
template <typename Body, typename Word>
void census_row_blocks(const uint8_t* src, std::ptrdiff_t stride, int width, int win_w, int win_h, Word* out,
                       Body body) {
  if (width < kLanes) {
    census_row_scalar(src, stride, width, win_w, win_h, out);
    return;
  }
  for (int x = 0;; x += kLanes) {
    if (x > width - kLanes) x = width - kLanes;
    body(x);
    if (x == width - kLanes) break;
  }
}

}  // namespace

void census_row_u32_scalar(const uint8_t* src, std::ptrdiff_t stride, int width, int win_w, int win_h, uint32_t* out) {
  census_row_scalar(src, stride, width, win_w, win_h, out);
}

void census_row_u64_scalar(const uint8_t* src, std::ptrdiff_t stride, int width, int win_w, int win_h, uint64_t* out) {
  census_row_scalar(src, stride, width, win_w, win_h, out);
}

void census_row_u32_neon(const uint8_t* src, std::ptrdiff_t stride, int width, int win_w, int win_h, uint32_t* out) {
  census_row_blocks(src, stride, width, win_w, win_h, out, [&](int x) {
    uint8x16_t p[4];
    census_planes(src, stride, x, win_w, win_h, p);
    // Byte planes -> one little-endian u32 per pixel.
    const uint8x16x2_t z01 = vzipq_u8(p[0], p[1]);
    const uint8x16x2_t z23 = vzipq_u8(p[2], p[3]);
    const uint16x8x2_t lo = vzipq_u16(vreinterpretq_u16_u8(z01.val[0]), vreinterpretq_u16_u8(z23.val[0]));
    const uint16x8x2_t hi = vzipq_u16(vreinterpretq_u16_u8(z01.val[1]), vreinterpretq_u16_u8(z23.val[1]));
    vst1q_u32(out + x, vreinterpretq_u32_u16(lo.val[0]));
    vst1q_u32(out + x + 4, vreinterpretq_u32_u16(lo.val[1]));
    vst1q_u32(out + x + 8, vreinterpretq_u32_u16(hi.val[0]));
    vst1q_u32(out + x + 12, vreinterpretq_u32_u16(hi.val[1]));
  });
}

void census_row_u64_neon(const uint8_t* src, std::ptrdiff_t stride, int width, int win_w, int win_h, uint64_t* out) {
  census_row_blocks(src, stride, width, win_w, win_h, out, [&](int x) {
    uint8x16_t p[8];
    census_planes(src, stride, x, win_w, win_h, p);
    // Byte planes -> u16 pairs -> u32 quads -> one little-endian u64 per pixel.
    uint16x8_t pairs[4][2];
    for (int i = 0; i < 4; ++i) {
      const uint8x16x2_t z = vzipq_u8(p[2 * i], p[2 * i + 1]);
      pairs[i][0] = vreinterpretq_u16_u8(z.val[0]);
      pairs[i][1] = vreinterpretq_u16_u8(z.val[1]);
    }
    for (int half = 0; half < 2; ++half) {
      const uint16x8x2_t low = vzipq_u16(pairs[0][half], pairs[1][half]);
      const uint16x8x2_t high = vzipq_u16(pairs[2][half], pairs[3][half]);
      for (int q = 0; q < 2; ++q) {
        const uint32x4x2_t w = vzipq_u32(vreinterpretq_u32_u16(low.val[q]), vreinterpretq_u32_u16(high.val[q]));
        uint64_t* dst = out + x + half * 8 + q * 4;
        vst1q_u64(dst, vreinterpretq_u64_u32(w.val[0]));
        vst1q_u64(dst + 2, vreinterpretq_u64_u32(w.val[1]));
      }
    }
  });
}

}  // namespace sh::simd

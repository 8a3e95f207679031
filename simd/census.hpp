#pragma once
#include <cstddef>
#include <cstdint>

namespace sh::simd {

// Census transform of one image row. `src` points at the row's first pixel inside a
// grey image padded by at least win_w/2 columns and win_h/2 rows on every side; `stride`
// is the padded row pitch. Bit b of a pixel's word is set when the b-th window neighbour
// (row-major, centre skipped) is darker than the centre. Windows have odd sides and at
// most 32 (u32) or 64 (u64) neighbours.
void census_row_u32_neon(const uint8_t* src, std::ptrdiff_t stride, int width, int win_w, int win_h, uint32_t* out);
void census_row_u32_scalar(const uint8_t* src, std::ptrdiff_t stride, int width, int win_w, int win_h, uint32_t* out);
void census_row_u64_neon(const uint8_t* src, std::ptrdiff_t stride, int width, int win_w, int win_h, uint64_t* out);
void census_row_u64_scalar(const uint8_t* src, std::ptrdiff_t stride, int width, int win_w, int win_h, uint64_t* out);

}  // namespace sh::simd

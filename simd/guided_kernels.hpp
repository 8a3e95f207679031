#pragma once
#include <cstdint>

// Row kernels of the O(1) guided filter over a cost volume (He et al., box sums).
// A "volume row" holds `n` columns of `num` costs: element (column i, slot k) is at
// i * num + k; num is a multiple of 16. Guide channels C are 1 (grey) or 3 (RGB);
// there are C + 1 running sums: of p and of I_c * p.
namespace sh::simd {

// Per-column constants of the guide, `stride` floats per column:
// grey (stride 3): mean_I, 1 / (N (var_I + eps)), N mean_I.
// RGB (stride 12): mean_c (3), (Sigma + eps U)^-1 / N as k00 k01 k02 k11 k12 k22,
// N mean_c (3).
constexpr int guide_constant_stride(int channels) {
  return channels == 1 ? 3 : 12;
}

// Vertical running sums: s[0] += p_new - p_old, s[c + 1] += I_c,new p_new - I_c,old p_old.
// Guide values are interleaved, C per column.
template <int C>
void vsum_update_neon(const uint16_t* p_new, const uint16_t* p_old, const uint8_t* g_new, const uint8_t* g_old, int n,
                      int num, uint32_t* const* s);
template <int C>
void vsum_update_scalar(const uint16_t* p_new, const uint16_t* p_old, const uint8_t* g_new, const uint8_t* g_old, int n,
                        int num, uint32_t* const* s);

// Horizontal box (radius r) over the vertical sums and the linear coefficients:
// for output column j the box covers sum columns j .. j + 2r (so s has n_out + 2r
// columns). Writes a_c = [(Sigma + eps U)^-1 cov(I, p)]_c and b' = N b, the scale that
// lets the output stage skip every division.
template <int C>
void box_coefficients_neon(const uint32_t* const* s, int n_out, int r, int num, const float* consts, float* const* a,
                           float* b);
template <int C>
void box_coefficients_scalar(const uint32_t* const* s, int n_out, int r, int num, const float* consts, float* const* a,
                             float* b);

// v += fresh - stale, elementwise over `count` floats (the vertical sums of a and b).
void fsum_update_neon(const float* fresh, const float* stale, int count, float* v);
void fsum_update_scalar(const float* fresh, const float* stale, int count, float* v);

// Horizontal box (radius r) over the vertical sums of a and b, then the filter output
// scaled by N^2: q = sum(a) . (N I) + sum(b'). `gain` holds N I_c, C per output column.
template <int C>
void box_output_neon(const float* const* va, const float* vb, int n_out, int r, int num, const float* gain, float* q);
template <int C>
void box_output_scalar(const float* const* va, const float* vb, int n_out, int r, int num, const float* gain, float* q);

// Fast guided filter (He & Sun 2015) on a grid subsampled by 2: the horizontal box sums of
// `planes` vertical-sum planes over n_out grid columns (the box covers sum columns j .. j + 2r).
void box_sums_neon(const float* const* v, int planes, int n_out, int r, int num, float* const* out);
void box_sums_scalar(const float* const* v, int planes, int n_out, int r, int num, float* const* out);

// out = (a + b) / 2 over `count` floats: the grid row between two grid rows.
void midpoint_neon(const float* a, const float* b, int count, float* out);
void midpoint_scalar(const float* a, const float* b, int count, float* out);

// Full-resolution output from grid sums (C planes of sum a, then sum b'): column i takes
// grid column i / 2 when even, the midpoint of i / 2 and i / 2 + 1 when odd (so the grid
// holds n / 2 + 1 columns), then q = sum(a) . (N I) + sum(b') as in box_output.
template <int C>
void upsample_output_neon(const float* const* t, int n, int num, const float* gain, float* q);
template <int C>
void upsample_output_scalar(const float* const* t, int n, int num, const float* gain, float* q);

}  // namespace sh::simd

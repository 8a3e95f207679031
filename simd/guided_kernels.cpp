#include "guided_kernels.hpp"

#include <cstddef>

#include "neon.hpp"

namespace sh::simd {
namespace {

inline std::ptrdiff_t at(int column, int num) {
  return static_cast<std::ptrdiff_t>(column) * num;
}

// Coefficients from box sums S0 = sum p, S[c+1] = sum I_c p (one disparity slot).
template <int C>
inline void coefficients_scalar(const float* S, const float* k, float* a, float& b) {
  if constexpr (C == 1) {
    const float t = S[1] - S[0] * k[0];
    a[0] = t * k[1];
    b = S[0] - a[0] * k[2];
  } else {
    float c[3];
    for (int e = 0; e < 3; ++e) c[e] = S[e + 1] - S[0] * k[e];
    a[0] = (c[0] * k[3] + c[1] * k[4]) + c[2] * k[5];
    a[1] = (c[0] * k[4] + c[1] * k[6]) + c[2] * k[7];
    a[2] = (c[0] * k[5] + c[1] * k[7]) + c[2] * k[8];
    b = S[0] - ((a[0] * k[9] + a[1] * k[10]) + a[2] * k[11]);
  }
}

template <int C>
inline void coefficients_neon(const float32x4_t* S, const float* k, float32x4_t* a, float32x4_t& b) {
  if constexpr (C == 1) {
    const float32x4_t t = vsubq_f32(S[1], vmulq_n_f32(S[0], k[0]));
    a[0] = vmulq_n_f32(t, k[1]);
    b = vsubq_f32(S[0], vmulq_n_f32(a[0], k[2]));
  } else {
    float32x4_t c[3];
    for (int e = 0; e < 3; ++e) c[e] = vsubq_f32(S[e + 1], vmulq_n_f32(S[0], k[e]));
    auto dot = [&](float k0, float k1, float k2) {
      return vaddq_f32(vaddq_f32(vmulq_n_f32(c[0], k0), vmulq_n_f32(c[1], k1)), vmulq_n_f32(c[2], k2));
    };
    a[0] = dot(k[3], k[4], k[5]);
    a[1] = dot(k[4], k[6], k[7]);
    a[2] = dot(k[5], k[7], k[8]);
    const float32x4_t ab =
        vaddq_f32(vaddq_f32(vmulq_n_f32(a[0], k[9]), vmulq_n_f32(a[1], k[10])), vmulq_n_f32(a[2], k[11]));
    b = vsubq_f32(S[0], ab);
  }
}

}  // namespace

template <int C>
void vsum_update_scalar(const uint16_t* p_new, const uint16_t* p_old, const uint8_t* g_new, const uint8_t* g_old, int n,
                        int num, uint32_t* const* s) {
  for (int i = 0; i < n; ++i) {
    const std::ptrdiff_t o = at(i, num);
    for (int k = 0; k < num; ++k) {
      const uint32_t pn = p_new[o + k];
      const uint32_t po = p_old[o + k];
      s[0][o + k] += pn - po;
      for (int c = 0; c < C; ++c) s[c + 1][o + k] += g_new[i * C + c] * pn - g_old[i * C + c] * po;
    }
  }
}

template <int C>
void vsum_update_neon(const uint16_t* p_new, const uint16_t* p_old, const uint8_t* g_new, const uint8_t* g_old, int n,
                      int num, uint32_t* const* s) {
  for (int i = 0; i < n; ++i) {
    const std::ptrdiff_t o = at(i, num);
    uint16_t wn[C], wo[C];
    for (int c = 0; c < C; ++c) {
      wn[c] = g_new[i * C + c];
      wo[c] = g_old[i * C + c];
    }
    for (int k = 0; k < num; k += 8) {
      const uint16x8_t pn = vld1q_u16(p_new + o + k);
      const uint16x8_t po = vld1q_u16(p_old + o + k);
      const uint16x4_t pn_lo = vget_low_u16(pn), pn_hi = vget_high_u16(pn);
      const uint16x4_t po_lo = vget_low_u16(po), po_hi = vget_high_u16(po);
      uint32_t* s0 = s[0] + o + k;
      vst1q_u32(s0, vsubw_u16(vaddw_u16(vld1q_u32(s0), pn_lo), po_lo));
      vst1q_u32(s0 + 4, vsubw_u16(vaddw_u16(vld1q_u32(s0 + 4), pn_hi), po_hi));
      for (int c = 0; c < C; ++c) {
        uint32_t* sc = s[c + 1] + o + k;
        vst1q_u32(sc, vmlsl_n_u16(vmlal_n_u16(vld1q_u32(sc), pn_lo, wn[c]), po_lo, wo[c]));
        vst1q_u32(sc + 4, vmlsl_n_u16(vmlal_n_u16(vld1q_u32(sc + 4), pn_hi, wn[c]), po_hi, wo[c]));
      }
    }
  }
}

template <int C>
void box_coefficients_scalar(const uint32_t* const* s, int n_out, int r, int num, const float* consts, float* const* a,
                             float* b) {
  constexpr int Q = C + 1;
  const int stride = guide_constant_stride(C);
  for (int k = 0; k < num; ++k) {
    uint32_t S[Q] = {};
    for (int t = 0; t <= 2 * r; ++t)
      for (int q = 0; q < Q; ++q) S[q] += s[q][at(t, num) + k];
    for (int j = 0; j < n_out; ++j) {
      float Sf[Q], aj[C], bj;
      for (int q = 0; q < Q; ++q) Sf[q] = static_cast<float>(static_cast<int32_t>(S[q]));
      coefficients_scalar<C>(Sf, consts + j * stride, aj, bj);
      for (int c = 0; c < C; ++c) a[c][at(j, num) + k] = aj[c];
      b[at(j, num) + k] = bj;
      if (j + 1 < n_out)
        for (int q = 0; q < Q; ++q) S[q] += s[q][at(j + 2 * r + 1, num) + k] - s[q][at(j, num) + k];
    }
  }
}

template <int C>
void box_coefficients_neon(const uint32_t* const* s, int n_out, int r, int num, const float* consts, float* const* a,
                           float* b) {
  constexpr int Q = C + 1;
  const int stride = guide_constant_stride(C);
  // Two vectors (8 slots) per pass keep two independent dependency chains per sum.
  for (int k = 0; k < num; k += 8) {
    uint32x4_t S[Q][2];
    for (int q = 0; q < Q; ++q) S[q][0] = S[q][1] = vdupq_n_u32(0);
    for (int t = 0; t <= 2 * r; ++t)
      for (int q = 0; q < Q; ++q)
        for (int h = 0; h < 2; ++h) S[q][h] = vaddq_u32(S[q][h], vld1q_u32(s[q] + at(t, num) + k + 4 * h));
    for (int j = 0; j < n_out; ++j) {
      const float* kj = consts + j * stride;
      for (int h = 0; h < 2; ++h) {
        float32x4_t Sf[Q], aj[C], bj;
        // Sums stay below 2^31: the signed conversion is exact and one x86 op.
        for (int q = 0; q < Q; ++q) Sf[q] = vcvtq_f32_s32(vreinterpretq_s32_u32(S[q][h]));
        coefficients_neon<C>(Sf, kj, aj, bj);
        for (int c = 0; c < C; ++c) vst1q_f32(a[c] + at(j, num) + k + 4 * h, aj[c]);
        vst1q_f32(b + at(j, num) + k + 4 * h, bj);
      }
      if (j + 1 < n_out)
        for (int q = 0; q < Q; ++q)
          for (int h = 0; h < 2; ++h) {
            const uint32x4_t in = vld1q_u32(s[q] + at(j + 2 * r + 1, num) + k + 4 * h);
            const uint32x4_t out = vld1q_u32(s[q] + at(j, num) + k + 4 * h);
            S[q][h] = vaddq_u32(S[q][h], vsubq_u32(in, out));
          }
    }
  }
}

void fsum_update_scalar(const float* fresh, const float* stale, int count, float* v) {
  for (int i = 0; i < count; ++i) v[i] = v[i] + (fresh[i] - stale[i]);
}

void fsum_update_neon(const float* fresh, const float* stale, int count, float* v) {
  int i = 0;
  for (; i + 4 <= count; i += 4)
    vst1q_f32(v + i, vaddq_f32(vld1q_f32(v + i), vsubq_f32(vld1q_f32(fresh + i), vld1q_f32(stale + i))));
  for (; i < count; ++i) v[i] = v[i] + (fresh[i] - stale[i]);
}

template <int C>
void box_output_scalar(const float* const* va, const float* vb, int n_out, int r, int num, const float* gain,
                       float* q) {
  for (int k = 0; k < num; ++k) {
    float Sa[C] = {}, Sb = 0.0f;
    for (int t = 0; t <= 2 * r; ++t) {
      for (int c = 0; c < C; ++c) Sa[c] = Sa[c] + va[c][at(t, num) + k];
      Sb = Sb + vb[at(t, num) + k];
    }
    for (int j = 0; j < n_out; ++j) {
      const float* g = gain + j * C;
      float out = Sb;
      for (int c = 0; c < C; ++c) out = out + Sa[c] * g[c];
      q[at(j, num) + k] = out;
      if (j + 1 < n_out) {
        const std::ptrdiff_t in = at(j + 2 * r + 1, num) + k, old = at(j, num) + k;
        for (int c = 0; c < C; ++c) Sa[c] = Sa[c] + (va[c][in] - va[c][old]);
        Sb = Sb + (vb[in] - vb[old]);
      }
    }
  }
}

template <int C>
void box_output_neon(const float* const* va, const float* vb, int n_out, int r, int num, const float* gain, float* q) {
  for (int k = 0; k < num; k += 8) {
    float32x4_t Sa[C][2], Sb[2];
    for (int h = 0; h < 2; ++h) {
      Sb[h] = vdupq_n_f32(0.0f);
      for (int c = 0; c < C; ++c) Sa[c][h] = vdupq_n_f32(0.0f);
    }
    for (int t = 0; t <= 2 * r; ++t)
      for (int h = 0; h < 2; ++h) {
        for (int c = 0; c < C; ++c) Sa[c][h] = vaddq_f32(Sa[c][h], vld1q_f32(va[c] + at(t, num) + k + 4 * h));
        Sb[h] = vaddq_f32(Sb[h], vld1q_f32(vb + at(t, num) + k + 4 * h));
      }
    for (int j = 0; j < n_out; ++j) {
      const float* g = gain + j * C;
      for (int h = 0; h < 2; ++h) {
        float32x4_t out = Sb[h];
        for (int c = 0; c < C; ++c) out = vaddq_f32(out, vmulq_n_f32(Sa[c][h], g[c]));
        vst1q_f32(q + at(j, num) + k + 4 * h, out);
      }
      if (j + 1 < n_out) {
        const std::ptrdiff_t in = at(j + 2 * r + 1, num) + k, old = at(j, num) + k;
        for (int h = 0; h < 2; ++h) {
          for (int c = 0; c < C; ++c)
            Sa[c][h] = vaddq_f32(Sa[c][h], vsubq_f32(vld1q_f32(va[c] + in + 4 * h), vld1q_f32(va[c] + old + 4 * h)));
          Sb[h] = vaddq_f32(Sb[h], vsubq_f32(vld1q_f32(vb + in + 4 * h), vld1q_f32(vb + old + 4 * h)));
        }
      }
    }
  }
}

void box_sums_scalar(const float* const* v, int planes, int n_out, int r, int num, float* const* out) {
  for (int p = 0; p < planes; ++p)
    for (int k = 0; k < num; ++k) {
      float S = 0.0f;
      for (int t = 0; t <= 2 * r; ++t) S = S + v[p][at(t, num) + k];
      for (int j = 0; j < n_out; ++j) {
        out[p][at(j, num) + k] = S;
        if (j + 1 < n_out) S = S + (v[p][at(j + 2 * r + 1, num) + k] - v[p][at(j, num) + k]);
      }
    }
}

void box_sums_neon(const float* const* v, int planes, int n_out, int r, int num, float* const* out) {
  for (int p = 0; p < planes; ++p)
    for (int k = 0; k < num; k += 8) {
      float32x4_t S[2] = {vdupq_n_f32(0.0f), vdupq_n_f32(0.0f)};
      for (int t = 0; t <= 2 * r; ++t)
        for (int h = 0; h < 2; ++h) S[h] = vaddq_f32(S[h], vld1q_f32(v[p] + at(t, num) + k + 4 * h));
      for (int j = 0; j < n_out; ++j) {
        for (int h = 0; h < 2; ++h) vst1q_f32(out[p] + at(j, num) + k + 4 * h, S[h]);
        if (j + 1 < n_out) {
          const float* in = v[p] + at(j + 2 * r + 1, num) + k;
          const float* old = v[p] + at(j, num) + k;
          for (int h = 0; h < 2; ++h) S[h] = vaddq_f32(S[h], vsubq_f32(vld1q_f32(in + 4 * h), vld1q_f32(old + 4 * h)));
        }
      }
    }
}

void midpoint_scalar(const float* a, const float* b, int count, float* out) {
  for (int i = 0; i < count; ++i) out[i] = (a[i] + b[i]) * 0.5f;
}

void midpoint_neon(const float* a, const float* b, int count, float* out) {
  int i = 0;
  for (; i + 4 <= count; i += 4) vst1q_f32(out + i, vmulq_n_f32(vaddq_f32(vld1q_f32(a + i), vld1q_f32(b + i)), 0.5f));
  for (; i < count; ++i) out[i] = (a[i] + b[i]) * 0.5f;
}

template <int C>
void upsample_output_scalar(const float* const* t, int n, int num, const float* gain, float* q) {
  for (int i = 0; i < n; ++i) {
    const int j = i / 2;
    const bool odd = i & 1;
    const float* g = gain + i * C;
    for (int k = 0; k < num; ++k) {
      auto value = [&](int p) {
        const float a = t[p][at(j, num) + k];
        return odd ? (a + t[p][at(j + 1, num) + k]) * 0.5f : a;
      };
      float out = value(C);
      for (int c = 0; c < C; ++c) out = out + value(c) * g[c];
      q[at(i, num) + k] = out;
    }
  }
}

template <int C>
void upsample_output_neon(const float* const* t, int n, int num, const float* gain, float* q) {
  for (int i = 0; i < n; ++i) {
    const int j = i / 2;
    const bool odd = i & 1;
    const float* g = gain + i * C;
    for (int k = 0; k < num; k += 4) {
      auto value = [&](int p) {
        const float32x4_t a = vld1q_f32(t[p] + at(j, num) + k);
        return odd ? vmulq_n_f32(vaddq_f32(a, vld1q_f32(t[p] + at(j + 1, num) + k)), 0.5f) : a;
      };
      float32x4_t out = value(C);
      for (int c = 0; c < C; ++c) out = vaddq_f32(out, vmulq_n_f32(value(c), g[c]));
      vst1q_f32(q + at(i, num) + k, out);
    }
  }
}

#define SH_INSTANTIATE(C)                                                                                             \
  template void vsum_update_neon<C>(const uint16_t*, const uint16_t*, const uint8_t*, const uint8_t*, int, int,       \
                                    uint32_t* const*);                                                                \
  template void vsum_update_scalar<C>(const uint16_t*, const uint16_t*, const uint8_t*, const uint8_t*, int, int,     \
                                      uint32_t* const*);                                                              \
  template void box_coefficients_neon<C>(const uint32_t* const*, int, int, int, const float*, float* const*, float*); \
  template void box_coefficients_scalar<C>(const uint32_t* const*, int, int, int, const float*, float* const*,        \
                                           float*);                                                                   \
  template void box_output_neon<C>(const float* const*, const float*, int, int, int, const float*, float*);           \
  template void box_output_scalar<C>(const float* const*, const float*, int, int, int, const float*, float*);         \
  template void upsample_output_neon<C>(const float* const*, int, int, const float*, float*);                         \
  template void upsample_output_scalar<C>(const float* const*, int, int, const float*, float*);
SH_INSTANTIATE(1)
SH_INSTANTIATE(3)
#undef SH_INSTANTIATE

}  // namespace sh::simd

#include "background_gmm.hpp"

#include <algorithm>
#include <utility>

#include "neon.hpp"

namespace sh::simd {
namespace {

struct Component {
  float weight, variance, mean[3];
};

}  // namespace

// Per pixel: the components in their slots, updated one by one; an updated owner and a new
// component are moved up by insertion to keep the order by weight.
void gmm_update_scalar(const uint8_t* rgb, int n, const GmmStep& step, float* model, uint8_t* foreground) {
  for (int i = 0; i < n; ++i) {
    float* at = model + gmm_index(i, 0, 0);
    Component c[kGmmSlots];
    int used = 0;
    for (int m = 0; m < kGmmSlots; ++m) {
      c[m] = {at[gmm_index(0, m, kGmmWeight)],
              at[gmm_index(0, m, kGmmVariance)],
              {at[gmm_index(0, m, kGmmMeanR)], at[gmm_index(0, m, kGmmMeanG)], at[gmm_index(0, m, kGmmMeanB)]}};
      used += c[m].weight > 0;
    }
    const float x[3] = {static_cast<float>(rgb[3 * i]), static_cast<float>(rgb[3 * i + 1]),
                        static_cast<float>(rgb[3 * i + 2])};
    bool background = false, owned = false;
    float total = 0, share = 0;
    for (int m = 0; m < used; ++m) {
      const float d0 = x[0] - c[m].mean[0], d1 = x[1] - c[m].mean[1], d2 = x[2] - c[m].mean[2];
      const float dist2 = d0 * d0 + d1 * d1 + d2 * d2;
      // The first components up to the background ratio of the weight model the background.
      if (share < step.background_ratio && dist2 < step.var_threshold * c[m].variance) background = true;
      share += c[m].weight;
      float w = c[m].weight * (1 - step.alpha) - step.prune;
      const bool owner = !owned && dist2 < step.var_threshold_gen * c[m].variance;
      if (owner) {
        owned = true;
        w += step.alpha;
        const float k = step.alpha / w;
        c[m].mean[0] += k * d0;
        c[m].mean[1] += k * d1;
        c[m].mean[2] += k * d2;
        c[m].variance = std::clamp(c[m].variance + k * (dist2 - c[m].variance), step.var_min, step.var_max);
      }
      c[m].weight = w;
      if (owner)
        for (int j = m; j > 0 && c[j].weight > c[j - 1].weight; --j) std::swap(c[j], c[j - 1]);
    }
    // Drop the components the prior has driven out, then renormalise.
    int kept = 0;
    for (int m = 0; m < used; ++m)
      if (c[m].weight > 0) {
        c[kept++] = c[m];
        total += c[m].weight;
      }
    used = kept;
    if (!owned) {  // a new component for this colour, replacing the weakest when full
      const bool full = used == kGmmSlots;
      const int slot = full ? kGmmSlots - 1 : used++;
      if (full) total -= c[slot].weight;
      c[slot] = {step.alpha, step.var_init, {x[0], x[1], x[2]}};
      total += step.alpha;
      for (int j = slot; j > 0 && c[j].weight > c[j - 1].weight; --j) std::swap(c[j], c[j - 1]);
    }
    for (int m = 0; m < kGmmSlots; ++m) {
      at[gmm_index(0, m, kGmmWeight)] = m < used ? c[m].weight / total : 0.0f;
      at[gmm_index(0, m, kGmmVariance)] = c[m].variance;
      for (int f = 0; f < 3; ++f) at[gmm_index(0, m, kGmmMeanR + f)] = c[m].mean[f];
    }
    foreground[i] = background ? 0 : 255;
  }
}

namespace {

struct Lanes {
  float32x4_t weight, variance, mean[3];
};

float32x4_t select(uint32x4_t mask, float32x4_t a, float32x4_t b) {
  return vbslq_f32(mask, a, b);
}

Lanes select(uint32x4_t mask, const Lanes& a, const Lanes& b) {
  return {select(mask, a.weight, b.weight),
          select(mask, a.variance, b.variance),
          {select(mask, a.mean[0], b.mean[0]), select(mask, a.mean[1], b.mean[1]), select(mask, a.mean[2], b.mean[2])}};
}

float32x4_t squared_norm(const float32x4_t d[3]) {
  return vaddq_f32(vaddq_f32(vmulq_f32(d[0], d[0]), vmulq_f32(d[1], d[1])), vmulq_f32(d[2], d[2]));
}

float32x4_t positive_or_zero(float32x4_t v, float32x4_t zero) {
  return select(vcgtq_f32(v, zero), v, zero);
}

struct Splat {
  float32x4_t zero, alpha, keep, prune, var_threshold, var_threshold_gen, var_init, var_min, var_max, ratio;
  explicit Splat(const GmmStep& s)
      : zero(vdupq_n_f32(0)),
        alpha(vdupq_n_f32(s.alpha)),
        keep(vdupq_n_f32(1 - s.alpha)),
        prune(vdupq_n_f32(s.prune)),
        var_threshold(vdupq_n_f32(s.var_threshold)),
        var_threshold_gen(vdupq_n_f32(s.var_threshold_gen)),
        var_init(vdupq_n_f32(s.var_init)),
        var_min(vdupq_n_f32(s.var_min)),
        var_max(vdupq_n_f32(s.var_max)),
        ratio(vdupq_n_f32(s.background_ratio)) {}
};

// Four pixels, branch-free; the same float operations in the same order as the scalar
// twin. Insertion into a list sorted by weight (ties stay first) lands where the sort
// does, so the moved component - the updated owner, else the new one - is written straight
// to its place: after the slots before its own that weigh at least as much, the slots in
// between move down by one. Returns the background mask.
uint32x4_t update_four(const float32x4_t x[3], const Splat& k, float* block) {
  Lanes c[kGmmSlots];
  for (int m = 0; m < kGmmSlots; ++m) {
    c[m].weight = vld1q_f32(block + gmm_index(0, m, kGmmWeight));
    c[m].variance = vld1q_f32(block + gmm_index(0, m, kGmmVariance));
    for (int f = 0; f < 3; ++f) c[m].mean[f] = vld1q_f32(block + gmm_index(0, m, kGmmMeanR + f));
  }
  uint32x4_t background = vdupq_n_u32(0), owned = background, slot = background, kept = background;
  float32x4_t share = k.zero, kept_total = k.zero;
  Lanes owner = {k.zero, k.zero, {k.zero, k.zero, k.zero}};  // before its update, weight decayed
  for (int m = 0; m < kGmmSlots; ++m) {
    const uint32x4_t live = vcgtq_f32(c[m].weight, k.zero);
    float32x4_t d[3];
    for (int f = 0; f < 3; ++f) d[f] = vsubq_f32(x[f], c[m].mean[f]);
    const float32x4_t dist2 = squared_norm(d);
    const uint32x4_t matches =
        vandq_u32(vcltq_f32(share, k.ratio), vcltq_f32(dist2, vmulq_f32(k.var_threshold, c[m].variance)));
    background = vorrq_u32(background, vandq_u32(live, matches));
    share = vaddq_f32(share, c[m].weight);
    c[m].weight = vsubq_f32(vmulq_f32(c[m].weight, k.keep), k.prune);
    const uint32x4_t is_owner =
        vbicq_u32(vandq_u32(live, vcltq_f32(dist2, vmulq_f32(k.var_threshold_gen, c[m].variance))), owned);
    owned = vorrq_u32(owned, is_owner);
    owner = select(is_owner, c[m], owner);
    slot = vbslq_u32(is_owner, vdupq_n_u32(m), slot);
    const uint32x4_t survives = vcgtq_f32(c[m].weight, k.zero);
    kept = vsubq_u32(kept, survives);  // masks are all ones: -1
    kept_total = vaddq_f32(kept_total, select(survives, c[m].weight, k.zero));
  }

  // The owner's distance again (the same value): fewer live registers in the loop.
  float32x4_t owner_d[3];
  for (int f = 0; f < 3; ++f) owner_d[f] = vsubq_f32(x[f], owner.mean[f]);
  const float32x4_t owner_dist2 = squared_norm(owner_d);
  Lanes moved;
  const float32x4_t owner_weight = vaddq_f32(owner.weight, k.alpha);
  const float32x4_t rate = divide(k.alpha, owner_weight);
  moved.weight = select(owned, owner_weight, k.alpha);
  for (int f = 0; f < 3; ++f)
    moved.mean[f] = select(owned, vaddq_f32(owner.mean[f], vmulq_f32(rate, owner_d[f])), x[f]);
  const float32x4_t variance = vaddq_f32(owner.variance, vmulq_f32(rate, vsubq_f32(owner_dist2, owner.variance)));
  moved.variance = select(owned, vmaxq_f32(vminq_f32(variance, k.var_max), k.var_min), k.var_init);
  // Without an owner the new component takes the first free slot, or the weakest's.
  slot = vbslq_u32(owned, slot, vminq_u32(kept, vdupq_n_u32(kGmmSlots - 1)));
  uint32x4_t place = vdupq_n_u32(0);
  for (int m = 0; m + 1 < kGmmSlots; ++m)
    place = vsubq_u32(place, vandq_u32(vcltq_u32(vdupq_n_u32(m), slot), vcgeq_f32(c[m].weight, moved.weight)));

  Lanes out[kGmmSlots];
  float32x4_t moved_total = k.zero;
  for (int j = 0; j < kGmmSlots; ++j) {
    const uint32x4_t lane_j = vdupq_n_u32(j);
    const uint32x4_t shifted = vandq_u32(vcltq_u32(place, lane_j), vcleq_u32(lane_j, slot));
    out[j] = select(vceqq_u32(place, lane_j), moved, j > 0 ? select(shifted, c[j - 1], c[j]) : c[j]);
    out[j].weight = positive_or_zero(out[j].weight, k.zero);  // dropped: at the end, freed
    moved_total = vaddq_f32(moved_total, out[j].weight);
  }
  // The totals in the scalar twin's order: over the final slots with an owner; else over
  // the survivors in their slots, less the replaced weakest, plus the new one.
  const uint32x4_t full = vcgtq_f32(c[kGmmSlots - 1].weight, k.zero);
  const float32x4_t with_new =
      vaddq_f32(select(full, vsubq_f32(kept_total, c[kGmmSlots - 1].weight), kept_total), k.alpha);
  const float32x4_t total = select(owned, moved_total, with_new);
  for (int j = 0; j < kGmmSlots; ++j) {
    vst1q_f32(block + gmm_index(0, j, kGmmWeight), divide(out[j].weight, total));
    vst1q_f32(block + gmm_index(0, j, kGmmVariance), out[j].variance);
    for (int f = 0; f < 3; ++f) vst1q_f32(block + gmm_index(0, j, kGmmMeanR + f), out[j].mean[f]);
  }
  return background;
}

}  // namespace

void gmm_update_neon(const uint8_t* rgb, int n, const GmmStep& step, float* model, uint8_t* foreground) {
  const Splat k(step);
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    const uint8x8x3_t p = vld3_u8(rgb + 3 * i);
    uint16x8_t wide[3];
    for (int f = 0; f < 3; ++f) wide[f] = vmovl_u8(p.val[f]);
    float32x4_t lo[3], hi[3];
    for (int f = 0; f < 3; ++f) {
      lo[f] = vcvtq_f32_u32(vmovl_u16(vget_low_u16(wide[f])));
      hi[f] = vcvtq_f32_u32(vmovl_u16(vget_high_u16(wide[f])));
    }
    const uint32x4_t bg_lo = update_four(lo, k, model + gmm_index(i, 0, 0)),
                     bg_hi = update_four(hi, k, model + gmm_index(i + kGmmLanes, 0, 0));
    vst1_u8(foreground + i, vmvn_u8(vmovn_u16(vcombine_u16(vmovn_u32(bg_lo), vmovn_u32(bg_hi)))));
  }
  gmm_update_scalar(rgb + 3 * i, n - i, step, model + gmm_index(i, 0, 0), foreground + i);
}

}  // namespace sh::simd

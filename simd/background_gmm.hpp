#pragma once
#include <cstddef>
#include <cstdint>

namespace sh::simd {

// One frame of Zivkovic's adaptive Gaussian mixture (see skin/background_gmm.hpp) over n
// interleaved RGB pixels: classify each pixel, then update its mixture.
//
// The mixtures are stored by blocks of four pixels, structure of arrays inside a block: one
// vector holds one field of one slot for the block's four pixels (a lane each), and the
// block's 20 vectors lie together, so the kernel reads one stream with fixed offsets. A
// pixel's components fill its first slots by falling weight; a slot is free exactly when
// its weight is 0 (a live component always has a weight > 0 after the renormalisation), so
// no separate count is kept. Start from all zeros.
constexpr int kGmmSlots = 4, kGmmLanes = 4;
enum GmmField { kGmmWeight, kGmmVariance, kGmmMeanR, kGmmMeanG, kGmmMeanB, kGmmFields };
constexpr std::size_t kGmmBlock = kGmmSlots * kGmmFields * kGmmLanes;  // floats

constexpr std::size_t gmm_model_size(int pixels) {
  return (static_cast<std::size_t>(pixels) + kGmmLanes - 1) / kGmmLanes * kGmmBlock;
}
constexpr std::size_t gmm_index(int pixel, int slot, int field) {
  return static_cast<std::size_t>(pixel / kGmmLanes) * kGmmBlock +
         static_cast<std::size_t>((kGmmFields * slot + field) * kGmmLanes + pixel % kGmmLanes);
}

struct GmmStep {
  float alpha;              // learning rate of this frame
  float prune;              // alpha * c_T
  float var_threshold;      // background match (squared Mahalanobis distance)
  float var_threshold_gen;  // update an existing component
  float var_init, var_min, var_max;
  float background_ratio;
};

// model holds gmm_model_size(n) floats; foreground[i] = 255 where pixel i matches none
// of its background components, else 0.
void gmm_update_neon(const uint8_t* rgb, int n, const GmmStep& step, float* model, uint8_t* foreground);
void gmm_update_scalar(const uint8_t* rgb, int n, const GmmStep& step, float* model, uint8_t* foreground);

}  // namespace sh::simd

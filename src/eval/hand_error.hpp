#pragma once
#include <vector>

#include "image/image.hpp"

namespace sh {

// The disparity error on a GT hand mask, pooled over frames, and where it comes from: by
// the first (traditional) stereo pass's flags and by distance to the silhouette (the image
// border counts as silhouette). Pixels without a disparity (< 0) are left out.
class HandDisparityError {
 public:
  enum class Flag { consistent, occluded, unstable, both };
  enum class Band { edge, near_edge, inside };  // 1 px, 2-3 px, farther from the silhouette
  struct Group {
    double sum = 0, abs_sum = 0;
    long pixels = 0;
    double mae() const { return pixels ? abs_sum / static_cast<double>(pixels) : 0.0; }
  };

  // Masks: non-zero = set. Returns this frame's mean absolute error (0 without pixels).
  double add(const ImageF32& disparity, const ImageF32& truth, const ImageU8& hand, const ImageU8& occluded,
             const ImageU8& unstable);

  const Group& by_flag(Flag f) const { return by_flag_[static_cast<int>(f)]; }
  const Group& by_band(Band b) const { return by_band_[static_cast<int>(b)]; }
  const Group& all() const { return all_; }
  double share(const Group& g) const { return all_.pixels ? static_cast<double>(g.pixels) / all_.pixels : 0.0; }
  double mean_signed() const { return all_.pixels ? all_.sum / static_cast<double>(all_.pixels) : 0.0; }
  // Of the pixels, the share off by more than 2 px (Middlebury's "bad 2").
  double share_bad2() const { return all_.pixels ? static_cast<double>(bad2_) / all_.pixels : 0.0; }

 private:
  std::vector<int> distance_;
  Group by_flag_[4], by_band_[3], all_;
  long bad2_ = 0;
};

}  // namespace sh

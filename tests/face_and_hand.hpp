#pragma once
// A face at 1 m and a hand at 550 mm in front of it, in skin's colour on black, with their
// disparities (none elsewhere): the hand can leave and come back.
#include <cstdint>

#include "image/image.hpp"
#include "input/rig.hpp"

namespace sh::test {

struct FaceAndHand {
  explicit FaceAndHand(const StereoRig& rig)
      : left(rig.width, rig.height, 3),
        disparity(rig.width, rig.height, 1, -1.0f),
        focal_baseline(rig.fx * rig.baseline_mm) {
    blob(10, 20, 50, 70, 1000);
    hand(true);
  }
  void hand(bool in_view) { blob(90, 30, 120, 60, in_view ? 550 : 0); }

  ImageU8 left;
  ImageF32 disparity;

 private:
  // Skin at depth_mm, or black without a disparity for 0.
  void blob(int x0, int y0, int x1, int y1, float depth_mm) {
    const std::uint8_t skin[3] = {224, 172, 140};
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        for (int c = 0; c < 3; ++c) left.at(x, y, c) = depth_mm > 0 ? skin[c] : 0;
        disparity.at(x, y) = depth_mm > 0 ? focal_baseline / depth_mm : -1.0f;
      }
  }
  float focal_baseline;
};

}  // namespace sh::test

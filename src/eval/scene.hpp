#pragma once
#include <cstdint>

#include "image/image.hpp"

namespace sh {

// A stereo scene the binary makes itself, with exact ground truth: fronto-parallel
// textured layers (background, a rectangle, a disc) at sub-pixel disparities, seen by
// two sensors with different gain, offset and noise.
struct SyntheticScene {
  ImageU8 left, right;  // RGB
  ImageF32 disparity;   // left view ground truth
  ImageU8 visible;      // 255 where the left pixel is seen by the right camera
  int min_disparity = 0;
  int num_disparities = 0;
};

SyntheticScene make_layered_scene(int width, int height, std::uint32_t seed);

}  // namespace sh

#pragma once
#include <string>

#include "image/image.hpp"

namespace sh {

// A Middlebury v2 scene folder: left.png, right.png, gt.png (disparity x scale, 0 =
// unknown), mask_nonocc.png, mask_all.png, mask_disc.png (255 = evaluated).
struct MiddleburyScene {
  std::string name;
  float scale = 0;  // gt value per pixel of disparity
  ImageU8 left, right, gt, nonocc, all, disc;
};

// scale <= 0 takes the scene's published scale from its folder name (tsukuba 16,
// venus 8, teddy and cones 4) and fails for other names.
MiddleburyScene load_middlebury(const std::string& dir, float scale = 0);

struct BadPixelRates {
  double nonocc = 0, all = 0, disc = 0;  // percent of the mask's pixels
};

// Bad pixel: |d - gt| > threshold, counted over each mask's evaluated pixels.
BadPixelRates bad_pixel_rates(const ImageF32& disparity, const MiddleburyScene& scene, float threshold = 1.0f);

}  // namespace sh

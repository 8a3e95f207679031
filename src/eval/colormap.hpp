#pragma once
#include "image/image.hpp"

namespace sh {

// Disparity in [lo, hi] to a blue-to-red colour ramp; negative (invalid) is black.
ImageU8 colourise_disparity(const ImageF32& disparity, float lo, float hi);

// Disparity x 16 as 16-bit values (0 for invalid), as OpenCV's fixed-point maps.
ImageU16 disparity_x16(const ImageF32& disparity);

}  // namespace sh

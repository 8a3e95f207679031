#pragma once
// A generated stereo calibration for the rectification benchmarks: a 100 mm rig with
// barrel distortion and a small rotation between the cameras, at any image size.
#include <cstdint>

#include "rectify/rectifier.hpp"

namespace sh::bench {

inline StereoCalibration generated_calibration(int width, int height) {
  StereoCalibration c;
  c.source = "generated";
  c.width = width;
  c.height = height;
  const double f = 0.9 * width;
  c.left.K = {f, 0.0, 0.5 * width + 3.0, 0.0, f, 0.5 * height - 2.0, 0.0, 0.0, 1.0};
  c.right.K = {f * 1.01, 0.0, 0.5 * width - 4.0, 0.0, f * 1.01, 0.5 * height + 1.0, 0.0, 0.0, 1.0};
  c.left.distortion = {-0.25, 0.08, 0.001, -0.0005, -0.01, 0.0, 0.0, 0.0};
  c.right.distortion = {-0.22, 0.07, -0.0008, 0.0004, -0.01, 0.0, 0.0, 0.0};
  // About 1 degree about y and 0.5 about x.
  c.R = {0.99985, 0.0, 0.01745, 0.00015, 0.99996, -0.00873, -0.01745, 0.00873, 0.99981};
  c.T = {-100.0, 0.8, 1.5};
  return c;
}

inline ImageU8 textured_image(int width, int height, int channels) {
  ImageU8 image(width, height, channels);
  uint32_t state = 12345;
  for (auto& p : image.pixels) p = static_cast<uint8_t>((state = state * 1664525u + 1013904223u) >> 24);
  return image;
}

}  // namespace sh::bench

#pragma once
#include <string>

namespace sh {

// A rectified stereo pair: both cameras share the intrinsics; the right camera sits
// `baseline_mm` to the right of the left one, so a point at depth Z has disparity
// fx * baseline / Z. Coordinates are the left camera's, x right, y down, z forward (mm).
struct StereoRig {
  int width = 640;
  int height = 480;
  float fx = 822.79041f;  // STB's Bumblebee2 (docs/DATA.md)
  float fy = 822.79041f;
  float cx = 318.47345f;
  float cy = 250.31296f;
  float baseline_mm = 120.054f;

  float disparity(float depth_mm) const { return fx * baseline_mm / depth_mm; }
  void validate() const;  // throws sh::Error naming the bad value
};

// Key = value text (one per line), as written beside synthetic sequences (rig.txt).
std::string to_text(const StereoRig& rig);
StereoRig rig_from_text(const std::string& text, const std::string& where);

}  // namespace sh

#pragma once
// STB's rig at a quarter of its size: whole pipeline frames in a unit test's time.
#include "input/rig.hpp"
#include "stereo/stereo.hpp"

namespace sh::test {

inline StereoRig quarter_rig() {
  StereoRig r;
  r.width = 160;
  r.height = 120;
  r.fx = r.fy = 205.7f;
  r.cx = 79.6f;
  r.cy = 62.6f;
  return r;
}

// The stereo over the whole of `rig`'s image, `num_disparities` wide.
inline StereoConfig stereo_config(const StereoRig& rig, int num_disparities) {
  StereoConfig c;
  c.width = rig.width;
  c.height = rig.height;
  c.num_disparities = num_disparities;
  return c;
}

}  // namespace sh::test

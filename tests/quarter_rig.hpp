#pragma once
// STB's rig at a quarter of its size: whole pipeline frames in a unit test's time.
#include "input/rig.hpp"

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

}  // namespace sh::test

#pragma once
#include "input/rig.hpp"
#include "stereo/stereo.hpp"

namespace sh {

// Stereo for hands on a rig: disparities of hands from 280 mm to 1 m (at most 256), with
// room for the search window to follow a hand up to 180 mm from the camera. A given
// `min_disp` >= 0 or `num_disp` > 0 replaces the rig's.
StereoConfig hand_stereo_config(const StereoRig& rig, int min_disp, int num_disp, int threads, Aggregation aggregation);

}  // namespace sh

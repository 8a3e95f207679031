#include "stereo/hand_stereo.hpp"

#include <algorithm>

namespace sh {

StereoConfig hand_stereo_config(const StereoRig& rig, int min_disp, int num_disp, int threads,
                                Aggregation aggregation) {
  StereoConfig config;
  config.aggregation = aggregation;
  config.width = rig.width;
  config.height = rig.height;
  config.min_disparity = min_disp >= 0 ? min_disp : static_cast<int>(rig.disparity(1000.0f)) / 16 * 16;
  config.num_disparities =
      num_disp > 0 ? num_disp
                   : std::min(256, (static_cast<int>(rig.disparity(280.0f)) - config.min_disparity + 15) / 16 * 16);
  config.max_disparity = std::max(config.min_disparity + config.num_disparities,
                                  std::min(static_cast<int>(rig.disparity(180.0f)), rig.width));
  config.threads = threads;
  config.validate();
  return config;
}

}  // namespace sh

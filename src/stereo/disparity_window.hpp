#pragma once
#include <vector>

#include "image/image.hpp"
#include "stereo/stereo.hpp"

namespace sh {

// Slides the stereo search window with the hand. A hand nearer than the window's top is
// matched at a wrong disparity, and a window wide enough for every hand distance costs
// more than the whole pipeline's frame budget. So each frame the window ends `guard`
// above the hand's nearest part (its 98th-percentile disparity), or where it was
// configured if that is higher: it rises with a near hand and drops back as soon as the
// hand moves away, and far hands and the background keep the configured range.
class DisparityWindow {
 public:
  // guard 0: a quarter of the window. Throws sh::Error for an invalid configuration.
  explicit DisparityWindow(const StereoConfig& config, int guard = 0);

  // The next frame's min_disparity from this frame's hand mask and disparity.
  int follow(const ImageU8& mask, const ImageF32& disparity);

 private:
  int base_min_, num_, reach_, guard_;
  std::vector<int> histogram_;  // hand pixels per whole disparity
};

}  // namespace sh

#pragma once
#include <vector>

#include "image/image.hpp"
#include "stereo/stereo.hpp"

namespace sh {

// Slides the stereo search window with the hand. A hand nearer than the window's top is
// matched at a wrong disparity, and a window wide enough for every hand distance costs
// more than the whole pipeline's frame budget. So when the hand's nearest part (its
// 98th-percentile disparity) comes within `guard` of the window's top, the window moves up
// to end `guard` above it; it never drops below the configured window, so far hands and
// the background keep their range.
class DisparityWindow {
 public:
  // guard 0: a quarter of the window.
  explicit DisparityWindow(const StereoConfig& config, int guard = 0);

  // The next frame's min_disparity from this frame's hand mask and disparity.
  int follow(const ImageU8& mask, const ImageF32& disparity);

 private:
  int base_min_, num_, reach_, guard_;
  std::vector<int> histogram_;  // hand pixels per whole disparity
};

}  // namespace sh

#pragma once
#include <vector>

#include "image/image.hpp"
#include "stereo/stereo.hpp"

namespace sh {

class BufferList;

struct SearchWindow {
  int min_disparity = 0;
  int num_disparities = 0;
  bool operator==(const SearchWindow&) const = default;
};

// Moves the stereo search window with the hand. A hand nearer than the window's top is
// matched at a wrong disparity, and a window wide enough for every hand distance costs
// more than the whole pipeline's frame budget. So after each frame with a hand the window
// ends `guard` above the hand's nearest part (its 98th-percentile disparity):
// - slide: it keeps the configured width and starts no lower than the configured window;
// - narrow: it also starts where the configured window does, and is only as wide as that
//   needs (in steps of 16, at most the configured width, sliding when that is not
//   enough). The far end stays put, so that what lies behind the hand (the user's face,
//   skin at another depth) keeps its own disparity.
// It rises with a near hand and drops back as soon as the hand moves away. Without a hand
// it is the configured window, so that a hand is found at any distance it covers.
enum class WindowFit { slide, narrow };

class DisparityWindow {
 public:
  // The default guard, on the STB rig, lets a hand at 500 mm come 70 mm nearer in a
  // frame. Throws sh::Error for an invalid configuration or a negative guard.
  DisparityWindow(const StereoConfig& config, WindowFit fit, int guard = 32);

  // The next frame's window from this frame's hand mask and disparity.
  SearchWindow follow(const ImageU8& mask, const ImageF32& disparity);
  void account(BufferList& buffers) const;
  SearchWindow configured() const { return {base_min_, base_num_}; }
  // The far end of the last followed hand: its 2nd-percentile whole disparity; -1 when
  // that frame had no hand.
  int hand_floor() const { return hand_floor_; }

 private:
  WindowFit fit_;
  int base_min_, base_num_, guard_, reach_;
  int hand_floor_ = -1;
  std::vector<int> histogram_;  // hand pixels per whole disparity
};

}  // namespace sh

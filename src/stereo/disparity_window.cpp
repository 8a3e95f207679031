#include "stereo/disparity_window.hpp"

#include <algorithm>
#include <string>

#include "core/buffer_list.hpp"
#include "core/error.hpp"

namespace sh {

DisparityWindow::DisparityWindow(const StereoConfig& config, WindowFit fit, int guard)
    : fit_(fit),
      base_min_(config.min_disparity),
      base_num_(config.num_disparities),
      guard_(guard),
      reach_(config.reach()) {
  config.validate();  // before sizing anything from it
  if (guard < 0)
    throw Error("disparity window: the guard above the hand must not be negative, got " + std::to_string(guard));
  histogram_.assign(static_cast<std::size_t>(reach_), 0);
}

SearchWindow DisparityWindow::follow(const ImageU8& mask, const ImageF32& disparity) {
  if (mask.width != disparity.width || mask.height != disparity.height || mask.channels != 1)
    throw Error("disparity window: the hand mask (" + std::to_string(mask.width) + "x" + std::to_string(mask.height) +
                ") and the disparity (" + std::to_string(disparity.width) + "x" + std::to_string(disparity.height) +
                ") differ");
  constexpr int kMinPixels = 64;
  constexpr float kTailShare = 0.02f;  // of the hand's pixels, at either end
  std::fill(histogram_.begin(), histogram_.end(), 0);
  int pixels = 0;
  for (std::size_t i = 0; i < mask.pixels.size(); ++i) {
    const float d = disparity.pixels[i];
    if (!mask.pixels[i] || d < 0) continue;
    ++histogram_[std::min(static_cast<int>(d), reach_ - 1)];
    ++pixels;
  }
  hand_floor_ = -1;
  if (pixels < kMinPixels) return configured();
  int far = 0;
  for (int below = 0; far < reach_ - 1; ++far)
    if ((below += histogram_[far]) >= kTailShare * pixels) break;
  hand_floor_ = far;
  int near = reach_ - 1;
  for (int above = 0; near > 0; --near)
    if ((above += histogram_[near]) >= kTailShare * pixels) break;
  const int top = near + guard_;
  const int needed = (top - base_min_ + 15) / 16 * 16;
  const int num = fit_ == WindowFit::slide ? base_num_ : std::clamp(needed, 16, base_num_);
  return {std::clamp(top - num, base_min_, reach_ - num), num};
}

void DisparityWindow::account(BufferList& buffers) const {
  buffers.add("disparity window: histogram", histogram_);
}

}  // namespace sh

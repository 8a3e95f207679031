#include "eval/colormap.hpp"

#include <algorithm>
#include <cmath>

namespace sh {

ImageU8 colourise_disparity(const ImageF32& disparity, float lo, float hi) {
  ImageU8 out(disparity.width, disparity.height, 3);
  const float span = hi > lo ? hi - lo : 1.0f;
  for (std::size_t i = 0; i < disparity.pixels.size(); ++i) {
    const float d = disparity.pixels[i];
    if (d < 0) continue;
    const float t = std::clamp((d - lo) / span, 0.0f, 1.0f);
    // Piecewise-linear "jet": blue, cyan, yellow, red.
    auto ramp = [&](float centre) {
      return static_cast<std::uint8_t>(255.0f * std::clamp(1.5f - std::abs(4.0f * t - centre), 0.0f, 1.0f));
    };
    out.pixels[i * 3 + 0] = ramp(3.0f);
    out.pixels[i * 3 + 1] = ramp(2.0f);
    out.pixels[i * 3 + 2] = ramp(1.0f);
  }
  return out;
}

ImageU16 disparity_x16(const ImageF32& disparity) {
  ImageU16 out(disparity.width, disparity.height, 1);
  for (std::size_t i = 0; i < disparity.pixels.size(); ++i) {
    const float d = disparity.pixels[i];
    out.pixels[i] = d < 0 ? 0 : static_cast<std::uint16_t>(std::min(65535L, std::lround(d * 16.0f)));
  }
  return out;
}

}  // namespace sh

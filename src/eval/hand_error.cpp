#include "eval/hand_error.hpp"

#include <algorithm>
#include <cmath>

namespace sh {

double HandDisparityError::add(const ImageF32& disparity, const ImageF32& truth, const ImageU8& hand,
                               const ImageU8& occluded, const ImageU8& unstable) {
  const int w = hand.width, h = hand.height;
  distance_.assign(static_cast<std::size_t>(w) * h, 0);
  // Chessboard distance to the nearest non-hand pixel or the border, capped: two passes.
  constexpr int kFar = 4;
  auto at = [&](int x, int y) { return x < 0 || y < 0 || x >= w || y >= h ? 0 : distance_[y * w + x]; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (hand.at(x, y))
        distance_[y * w + x] =
            std::min({kFar, at(x - 1, y) + 1, at(x - 1, y - 1) + 1, at(x, y - 1) + 1, at(x + 1, y - 1) + 1});
  for (int y = h - 1; y >= 0; --y)
    for (int x = w - 1; x >= 0; --x)
      if (distance_[y * w + x])
        distance_[y * w + x] = std::min(
            {distance_[y * w + x], at(x + 1, y) + 1, at(x + 1, y + 1) + 1, at(x, y + 1) + 1, at(x - 1, y + 1) + 1});
  Group frame;
  for (std::size_t i = 0; i < distance_.size(); ++i) {
    if (!distance_[i] || disparity.pixels[i] < 0) continue;
    const double e = disparity.pixels[i] - truth.pixels[i];
    const int flag = (occluded.pixels[i] ? 1 : 0) + (unstable.pixels[i] ? 2 : 0);  // Flag's order
    const int band = distance_[i] == 1 ? 0 : distance_[i] <= 3 ? 1 : 2;            // Band's order
    for (Group* g : {&by_flag_[flag], &by_band_[band], &all_, &frame}) {
      g->sum += e;
      g->abs_sum += std::abs(e);
      ++g->pixels;
    }
    bad2_ += std::abs(e) > 2;
  }
  return frame.mae();
}

}  // namespace sh

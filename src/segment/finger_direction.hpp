#pragma once
#include <cmath>
#include <cstddef>

namespace sh {

// The image direction from the palm towards the fingers, from a distance transform of the
// hand (distance to the nearest pixel outside it, in any unit; 0 outside), over the box
// [x0, x1) x [y0, y1): the thin part of its medial axis (pixels whose distance is a local
// maximum, under thin_fraction of the palm's inscribed radius) outside 1.5 palm radii.
// False when fewer such pixels than the palm's radius in pixels stand out (a fist).
template <typename T>
bool finger_direction(const T* distance, int stride, int x0, int y0, int x1, int y1, float palm_x, float palm_y,
                      float palm_radius, float px_per_unit, float thin_fraction, float& ux, float& uy) {
  auto at = [&](int x, int y) -> T {
    return x < x0 || x >= x1 || y < y0 || y >= y1 ? T{0} : distance[static_cast<std::size_t>(y) * stride + x];
  };
  const float thin = thin_fraction * palm_radius, outside = 1.5f * palm_radius * px_per_unit;
  double sx = 0, sy = 0;
  long count = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const float dx = static_cast<float>(x) - palm_x, dy = static_cast<float>(y) - palm_y;
      const T d = at(x, y);
      if (d > 0 && d < thin && dx * dx + dy * dy > outside * outside && d >= at(x - 1, y) && d >= at(x + 1, y) &&
          d >= at(x, y - 1) && d >= at(x, y + 1)) {
        sx += dx;
        sy += dy;
        ++count;
      }
    }
  const double norm = std::hypot(sx, sy);
  if (count < palm_radius * px_per_unit || !(norm > 0)) return false;
  ux = static_cast<float>(sx / norm);
  uy = static_cast<float>(sy / norm);
  return true;
}

}  // namespace sh

#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "image/image.hpp"

namespace sh {

using Rgb = std::array<std::uint8_t, 3>;

inline void plot(ImageU8& rgb, int x, int y, const Rgb& c) {
  if (x < 0 || y < 0 || x >= rgb.width || y >= rgb.height) return;
  std::uint8_t* p = &rgb.pixels[3 * (static_cast<std::size_t>(y) * rgb.width + x)];
  p[0] = c[0];
  p[1] = c[1];
  p[2] = c[2];
}

// Bresenham, clipped per pixel.
inline void draw_line(ImageU8& rgb, float x0f, float y0f, float x1f, float y1f, const Rgb& c) {
  int x0 = static_cast<int>(std::lround(x0f)), y0 = static_cast<int>(std::lround(y0f));
  const int x1 = static_cast<int>(std::lround(x1f)), y1 = static_cast<int>(std::lround(y1f));
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0), sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  for (int err = dx + dy;;) {
    plot(rgb, x0, y0, c);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

inline void draw_circle(ImageU8& rgb, float cx, float cy, float r, const Rgb& c) {
  const int steps = std::max(8, static_cast<int>(6.3f * r));
  for (int k = 0; k < steps; ++k) {
    const float a = 6.2831853f * k / steps;
    plot(rgb, static_cast<int>(std::lround(cx + r * std::cos(a))), static_cast<int>(std::lround(cy + r * std::sin(a))),
         c);
  }
}

}  // namespace sh

#pragma once
#include <algorithm>
#include <cstddef>
#include <type_traits>

namespace sh {

// Skin-on-skin stereo errors leave holes of a few pixels that survive the segmenter's
// smoothing; a thumb-index ring is several per cent of the hand's area.
inline constexpr float kMaxHoleShare = 0.02f;

// Holes of a region that are small enough to be missed pixels rather than real gaps (a
// thumb-index ring, the space between fingers) become part of it, so that a distance
// transform over the result is not shrunk by them. In the box [x0, x1] x [y0, y1] of a
// buffer in full-image layout, region pixels hold `inside` and the rest 0 on entry. The
// outside is what reaches the box's border through non-region pixels, 8-connected (the
// complement of a 4-connected region: two fingers touching at a corner leave the gap
// between them open); every other component of non-region pixels with at most
// max_hole_share of the region's area is set to `inside`. `queue` holds one int per box
// pixel.
template <typename T>
void fill_small_holes(T* buffer, int stride, int x0, int y0, int x1, int y1, T inside, float max_hole_share,
                      int* queue) {
  static_assert(std::is_signed_v<T>, "-1 marks visited pixels");
  const T unvisited{0}, visited = static_cast<T>(-1);
  auto index = [&](int x, int y) { return static_cast<std::size_t>(y) * stride + x; };
  long area = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) area += buffer[index(x, y)] != unvisited;
  const long max_hole = static_cast<long>(max_hole_share * static_cast<float>(area));

  // Breadth-first over the 8-connected non-region pixels from queue[0, tail); returns the
  // new tail. Queue entries are box-relative pixel numbers.
  const int box_width = x1 - x0 + 1;
  auto flood = [&](int tail) {
    for (int head = 0; head < tail; ++head) {
      const int x = x0 + queue[head] % box_width, y = y0 + queue[head] / box_width;
      for (int ny = std::max(y0, y - 1); ny <= std::min(y1, y + 1); ++ny)
        for (int nx = std::max(x0, x - 1); nx <= std::min(x1, x + 1); ++nx) {
          T& v = buffer[index(nx, ny)];
          if (v == unvisited) v = visited, queue[tail++] = (ny - y0) * box_width + (nx - x0);
        }
    }
    return tail;
  };

  int tail = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      T& v = buffer[index(x, y)];
      if ((x == x0 || x == x1 || y == y0 || y == y1) && v == unvisited)
        v = visited, queue[tail++] = (y - y0) * box_width + (x - x0);
    }
  flood(tail);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      T& v = buffer[index(x, y)];
      if (v != unvisited) continue;
      v = visited;
      queue[0] = (y - y0) * box_width + (x - x0);
      const int size = flood(1);
      if (size <= max_hole)
        for (int k = 0; k < size; ++k) buffer[index(x0 + queue[k] % box_width, y0 + queue[k] / box_width)] = inside;
    }
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      if (buffer[index(x, y)] == visited) buffer[index(x, y)] = unvisited;
}

}  // namespace sh

#include "segment/region_holes.hpp"

#include <algorithm>
#include <cstddef>

namespace sh {

void fill_small_holes(int* buffer, int stride, int x0, int y0, int x1, int y1, int inside, float max_hole_share,
                      int* queue) {
  constexpr int unvisited = 0, visited = -1;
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
          int& v = buffer[index(nx, ny)];
          if (v == unvisited) {
            v = visited;
            queue[tail++] = (ny - y0) * box_width + (nx - x0);
          }
        }
    }
    return tail;
  };

  int tail = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      int& v = buffer[index(x, y)];
      if ((x == x0 || x == x1 || y == y0 || y == y1) && v == unvisited) {
        v = visited;
        queue[tail++] = (y - y0) * box_width + (x - x0);
      }
    }
  flood(tail);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      int& v = buffer[index(x, y)];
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

#pragma once
#include <cstdint>

namespace sh {

// A matching-cost volume that is computed on demand, one row at a time, so the
// aggregation never holds more than a few rows of it. Layout of a row:
// out[(x - x0) * num_disparities() + k] is the cost of disparity min_disparity() + k.
class CostSource {
 public:
  virtual ~CostSource() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual int min_disparity() const = 0;
  virtual int num_disparities() const = 0;
  virtual void row(int y, int x0, int x1, std::uint16_t* out) const = 0;
};

}  // namespace sh

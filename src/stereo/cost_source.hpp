#pragma once
#include <cstdint>

namespace sh {

// A matching-cost volume that is computed on demand, one row at a time, so the
// aggregation never holds more than a few rows of it. row() gives the n columns
// x0, x0 + step, ...: out[i * num_disparities() + k] is the cost of disparity
// min_disparity() + k at column x0 + i * step.
class CostSource {
 public:
  virtual ~CostSource() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual int min_disparity() const = 0;
  virtual int num_disparities() const = 0;
  virtual void row(int y, int x0, int step, int n, std::uint16_t* out) const = 0;
};

}  // namespace sh

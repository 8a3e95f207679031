#pragma once
#include <cstdint>
#include <vector>

#include "image/image.hpp"
#include "stereo/cost_source.hpp"
#include "stereo/guided_aggregation.hpp"

namespace sh {

struct SemiGlobalConfig {
  int width = 0;
  int height = 0;
  int num_disparities = 64;  // the most a cost volume may have (buffers are sized for it)
  // The cost is first summed over a (2 box_radius + 1)^2 window: single census costs
  // carry too little on skin for the paths alone.
  int box_radius = 2;
  // Penalties of a 1 px and of a larger disparity step along a path, in cost units per
  // pixel of the box (they are scaled by its area, so they do not change with it).
  int p1 = 8;
  int p2 = 128;

  int box_area() const { return (2 * box_radius + 1) * (2 * box_radius + 1); }

  // Throws sh::Error naming the first bad field.
  void validate() const;
};

// Semi-global aggregation (Hirschmueller 2008) over four paths (left, right, up, down)
// of a region: S(p, d) = sum over the paths r of L_r(p, d), with
//   L_r(p, d) = C(p, d) + min(L_r(p - r, d), L_r(p - r, d +- 1) + P1, min_k L_r(p - r, k) + P2)
//               - min_k L_r(p - r, k),
// C the box-summed cost (each pixel's cost clamped at 128), P1 and P2 the penalties
// times the box's area. Paths start at the region's border, so unlike the guided
// filter's a pixel's result depends on the whole region. The region's box-summed cost
// and path sums are held whole (16 bits each, sized for the whole image at
// construction), so memory is 4 W H D bytes. Scalar; one thread.
class SemiGlobalAggregation {
 public:
  explicit SemiGlobalAggregation(const SemiGlobalConfig& config);

  // The sink receives each row of the region in turn: the path sums as float (not
  // scaled as the guided filter's are), layout i * num + k.
  void run(const CostSource& costs, AggregatedRowSink& sink, const Rect& region);

 private:
  void box_costs(const CostSource& costs, const Rect& region);
  // One path along a row (dx = +-1) or down / up the columns (dy = +-1), added into sums_.
  void add_row_path(int y, int dx);
  void add_column_paths(int dy);

  SemiGlobalConfig config_;
  int p1_, p2_;  // scaled by the box's area
  int width_ = 0, height_ = 0, num_ = 0;  // this run's region and disparities
  std::vector<std::uint16_t> cost_, sums_;        // region volume, (y * width_ + x) * num_ + k
  std::vector<std::uint16_t> read_, horizontal_;  // cost rows as read, and summed along them
  std::vector<std::uint16_t> previous_, current_;  // path values of the last and this pixel (row)
  std::vector<float> output_;
};

}  // namespace sh

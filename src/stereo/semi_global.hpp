#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "core/thread_pool.hpp"
#include "image/image.hpp"
#include "stereo/cost_source.hpp"
#include "stereo/guided_aggregation.hpp"

namespace sh {

class BufferList;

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
  // The larger step's penalty where the colour image changes by more than edge_step
  // (grey levels, in any channel) between a path's pixel and the one before it, as in
  // Hirschmueller's intensity-adapted P2: depth jumps where the colour does. It is how the
  // colour image guides the constrained stereo's last pass, as the paper's does; at 16 the
  // segmentation benchmark's hand error falls on 11 of 12 sequences (PERFORMANCE.md). 0: off.
  int edge_step = 16;
  int p2_edge = 32;
  int threads = 1;  // the most workers a run may be given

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
// construction): 4 W H D bytes, W H bytes of edge bits, and 2 (2 box_radius + 6) W D
// bytes per worker for its rows. Workers take bands of rows for the box sums and the
// paths along rows, and bands of columns for the paths along columns, so the result
// does not depend on their number.
class SemiGlobalAggregation {
 public:
  explicit SemiGlobalAggregation(const SemiGlobalConfig& config);
  ~SemiGlobalAggregation();

  // The sink receives each row of the region once, from the pool's workers (rows in
  // any order): the path sums as float (not scaled as the guided filter's are), layout
  // i * num + k. The pool may have at most config.threads workers.
  // A guide (the configuration's size, grey or colour) lowers P2 at its edges
  // (edge_step > 0); without one, no step is an edge.
  void run(const CostSource& costs, AggregatedRowSink& sink, const Rect& region, ThreadPool& pool,
           const ImageU8* guide = nullptr);
  void account(BufferList& buffers) const;

 private:
  struct Worker;

  // Region rows [y0, y1): their box-summed costs and edges, then the two paths along each.
  void rows(const CostSource& costs, const Rect& region, int y0, int y1, Worker& w);
  void find_edges(int y0, int y1);
  // The paths down and up region columns [x0, x1).
  void columns(int x0, int x1, Worker& w);

  // The larger step's penalty into image pixel (x, y) from (x - dx, y - dy), a neighbour,
  // with a guide.
  std::uint16_t p2_into(int x, int y, int dx, int dy) const;

  SemiGlobalConfig config_;
  std::uint16_t p1_, p2_, p2_edge_;  // scaled by the box's area
  const ImageU8* guide_ = nullptr;   // this run's
  // Per image pixel of the region: bit 0 set where the guide steps from its left
  // neighbour, bit 1 from the one above.
  ImageU8 edges_;
  Rect region_;                             // this run's
  int width_ = 0, height_ = 0, num_ = 0;    // its size, and the disparities
  std::vector<std::uint16_t> cost_, sums_;  // region volume, (y * width_ + x) * num_ + k
  std::vector<std::uint16_t> zeros_;        // num_disparities zeros: sums_in of each row's first path
  std::vector<std::unique_ptr<Worker>> workers_;
};

}  // namespace sh

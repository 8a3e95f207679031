#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/thread_pool.hpp"
#include "stereo/cost_source.hpp"
#include "stereo/guide.hpp"

namespace sh {

class BufferList;

// Throws sh::Error, naming `who`, unless `region` is a non-empty part of a width x height image.
void check_region(const Rect& region, int width, int height, const char* who);

// Receives the aggregated costs of `n` columns of row y starting at column x0, layout
// i * num + k; from the guided filter scaled by N^2 (N = (2r + 1)^2). May be called
// concurrently for different rows.
class AggregatedRowSink {
 public:
  virtual ~AggregatedRowSink() = default;
  virtual void consume(int y, int x0, int n, const float* costs) = 0;
};

struct AggregationConfig {
  int width = 0;
  int height = 0;
  int num_disparities = 64;  // the most a cost volume may have (buffers are sized for it)
  int radius = 4;
  int guide_channels = 1;
  int threads = 1;
  // Bytes one worker may keep in cache (its rings of cost and coefficient rows): sets
  // the column tile width.
  std::size_t cache_budget = std::size_t{1} << 20;
  // 2: He & Sun's fast guided filter, box sums and coefficients on every second pixel
  // and row (radius in grid pixels), output interpolated back to full resolution.
  int subsample = 1;
  std::vector<int> worker_cpus;  // ThreadPool's: worker i on worker_cpus[i % size]
};

// Guided-filter cost aggregation (He et al. 2013) of every disparity slice at once,
// O(1) per pixel and disparity: vertical and horizontal running box sums over column
// tiles swept top to bottom, so memory is a few rows per tile, sized at construction.
// Threads take bands of rows. All of it runs on the guide's grid (the image itself unless
// subsampled); the sink always receives full-resolution rows.
class GuidedAggregation {
 public:
  explicit GuidedAggregation(const AggregationConfig& config);
  ~GuidedAggregation();

  const AggregationConfig& config() const { return config_; }
  int tile_width() const { return tile_width_; }
  // The workers, for the stages that follow the aggregation on the same frame.
  ThreadPool& pool() { return pool_; }
  const ThreadPool& pool() const { return pool_; }

  void run(const CostSource& costs, const GuideStatistics& guide, AggregatedRowSink& sink);
  // Only the pixels of `region` (inside the image, not empty): the sink receives its rows
  // and columns and nothing else. Costs within the filter's reach around it are read.
  void run(const CostSource& costs, const GuideStatistics& guide, AggregatedRowSink& sink, const Rect& region);
  void account(BufferList& buffers) const;

 private:
  struct Worker;
  struct Pass;
  class TileSweep;  // one tile's rows, top to bottom
  void run_band(const Pass& pass, int y0, int y1, int x0, int x1, Worker& w);
  void run_tile(const Pass& pass, int y0, int y1, int x0, int x1, Worker& w);

  AggregationConfig config_;
  int grid_width_, grid_height_;
  int tile_width_;  // grid columns
  int ring_rows_;   // coefficient rows and cost rows kept per tile: 2r + 2
  std::vector<std::uint16_t> zero_costs_;
  std::vector<float> zero_coefficients_;
  std::vector<std::unique_ptr<Worker>> workers_;
  ThreadPool pool_;
};

}  // namespace sh

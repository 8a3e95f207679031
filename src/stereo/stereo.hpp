#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "image/image.hpp"
#include "stereo/census_cost.hpp"
#include "stereo/guide.hpp"
#include "stereo/guided_aggregation.hpp"
#include "stereo/semi_global.hpp"

namespace sh {

enum class GuideKind { grey, rgb };
// guided: the paper's guided-filter aggregation (the default here). semiglobal:
// SemiGlobalAggregation in place of it, in the traditional pass and in the constrained
// stereo's last pass (its skin-guided pass stays guided); not the paper's, the hand
// commands' default, and it holds the region's volume whole (4 W H D bytes).
enum class Aggregation { guided, semiglobal };

struct StereoConfig {
  int width = 0;
  int height = 0;
  int min_disparity = 0;
  int num_disparities = 64;  // multiple of 16, at most 256; as built, also the widest window
  // A window moved by set_window() stays below this disparity; buffers are sized for it.
  // 0: the window does not move (min_disparity + num_disparities).
  int max_disparity = 0;
  CensusWindow census{9, 7};
  int radius = 11;  // guided filter box radius (full-resolution pixels)
  // 2: fast guided filter on every second pixel and row (box radius (radius + 1) / 2 on
  // that grid); 1: the exact filter at every pixel.
  int subsample = 2;
  float eps = 0.001f;  // guided filter regulariser, intensity in [0, 1]
  Aggregation aggregation = Aggregation::guided;
  SemiGlobalConfig semi_global;  // its size and disparities are this configuration's
  GuideKind guide = GuideKind::rgb;
  int lr_tolerance = 1;          // left-right check, pixels
  float unstable_below = 0.04f;  // cost confidence under which a pixel is unstable
  bool fill_holes = true;
  // Weighted median over the filled pixels (bilateral weights on the left image), as in
  // cost-volume filtering (Rhemann et al. 2011). Its cost grows with the filled area, so
  // the live path leaves it off (0); the Middlebury evaluation uses 5.
  int median_radius = 0;
  float median_sigma_space = 9.0f;   // pixels
  float median_sigma_colour = 0.1f;  // intensity in [0, 1]
  int threads = 1;
  std::vector<int> worker_cpus;  // worker i of the pools on worker_cpus[i % size]; empty: not pinned
  std::size_t cache_budget = STEREOHAND_CACHE_BUDGET;  // from the board file

  int reach() const { return max_disparity > 0 ? max_disparity : min_disparity + num_disparities; }
  // The semi-global configuration with this one's image size and disparities.
  SemiGlobalConfig semi_global_config() const;

  // Throws sh::Error naming the first bad field.
  void validate() const;
};

// The guided filter's box radius on the (possibly subsampled) grid it runs on, and the
// aggregation of a stereo configuration for a guide of that many channels.
int grid_radius(const StereoConfig& c);
AggregationConfig aggregation_config(const StereoConfig& c, int guide_channels);

// The outputs of one frame, sized once. Disparities are in pixels; an invalid disparity
// is -1 (no right pixel: the search range leaves the image).
struct StereoResult {
  ImageF32 disparity;        // after the left-right check and hole filling
  ImageF32 raw_disparity;    // winner-take-all with sub-pixel refinement
  ImageU8 occluded;          // 255 where the left-right check fails
  ImageU8 unstable;          // 255 where confidence < unstable_below
  ImageF32 confidence;       // |(M1 - M2) / M2|
  ImageF32 right_disparity;  // integer winner of the right view (from the left volume)
};

// The paper's traditional local stereo: census cost, guided-filter aggregation (or the
// semi-global one, see Aggregation), winner-take-all with sub-pixel refinement,
// left-right check, cost confidence and hole filling. All memory is allocated by the
// constructor.
class TraditionalStereo {
 public:
  explicit TraditionalStereo(const StereoConfig& config);
  ~TraditionalStereo();

  // Rectified RGB (3 channels) or grey (1 channel) images of the configured size.
  const StereoResult& compute(const ImageU8& left, const ImageU8& right);

  // Searches [d, d + num) from the next frame on: num a multiple of 16 and at most the
  // num_disparities built with, the window within [0, reach()). config() tells the
  // current window.
  void set_window(int d, int num);
  // Matches only the left image's pixels in `region` from the next frame on (the whole
  // image by default); outside it every output is invalid (disparities -1, occluded,
  // unstable, confidence 0), and the right view's disparity is kept only where pixels of
  // the region match. Throws sh::Error if the region is empty or leaves the image.
  void set_region(const Rect& region);
  const Rect& region() const { return region_; }

  const StereoConfig& config() const { return config_; }
  const StereoResult& result() const { return result_; }
  const CensusCost& matching_cost() const { return census_; }
  const GuidedAggregation& aggregation() const { return aggregation_; }
  // Aggregates another cost volume over the region as the frame's own (the constrained
  // stereo's last pass): with the last frame's guide on the same workers, or
  // semi-globally, P2 lowered at the edges of `edges` if given (SemiGlobalConfig).
  void aggregate(const CostSource& costs, AggregatedRowSink& sink, const ImageU8* edges = nullptr);
  ThreadPool& pool() { return aggregation_.pool(); }
  const ThreadPool& pool() const { return aggregation_.pool(); }
  void account(BufferList& buffers) const;

 private:
  class WinnerSink;

  void invalidate_outputs();
  // Rows [y0, y1); rows are independent, so workers take bands.
  void check_consistency(int y0, int y1);
  void fill_holes(int y0, int y1);
  void weighted_median(const ImageU8& left);

  StereoConfig config_;
  Rect region_;
  ImageU8 left_grey_, right_grey_;
  CensusCost census_;
  GuideStatistics guide_;
  GuidedAggregation aggregation_;
  StereoResult result_;
  Image<std::int16_t> best_k_;
  ImageF32 best_cost_, second_cost_;
  Image<std::uint32_t> right_keys_;  // see simd::wta_right_update_neon
  ImageF32 filled_;
  std::unique_ptr<SemiGlobalAggregation> semi_global_;  // only with Aggregation::semiglobal
  std::vector<float> median_bins_, space_weight_, colour_weight_;
  std::unique_ptr<WinnerSink> sink_;
};

}  // namespace sh

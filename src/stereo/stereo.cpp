#include "stereo/stereo.hpp"

#include <algorithm>
#include <cmath>

#include "core/buffer_list.hpp"
#include "core/error.hpp"
#include "image/convert.hpp"
#include "simd/wta.hpp"

namespace sh {

void StereoConfig::validate() const {
  auto fail = [](const std::string& m) { throw Error(m); };
  if (width <= 0 || height <= 0) fail("image size must be positive");
  if (num_disparities < 16 || num_disparities > 256 || num_disparities % 16 != 0)
    fail("num-disp must be a multiple of 16 in [16, 256], got " + std::to_string(num_disparities));
  if (min_disparity < 0) fail("min-disp must be >= 0, got " + std::to_string(min_disparity));
  if (min_disparity + num_disparities > width)
    fail("disparity range [" + std::to_string(min_disparity) + ", " + std::to_string(min_disparity + num_disparities) +
         ") is wider than the image (" + std::to_string(width) + " px)");
  if (max_disparity != 0 && (max_disparity < min_disparity + num_disparities || max_disparity > width))
    fail("max-disp must be 0 or in [" + std::to_string(min_disparity + num_disparities) + ", " + std::to_string(width) +
         "], got " + std::to_string(max_disparity));
  if (census.width % 2 == 0 || census.height % 2 == 0 || census.width < 3 || census.height < 3 || census.bits() > 64)
    fail("census window must have odd sides >= 3 and at most 65 pixels, got " + std::to_string(census.width) + "x" +
         std::to_string(census.height));
  if (radius < 1 || 2 * radius + 1 > std::min(width, height))
    fail("radius must be in [1, " + std::to_string((std::min(width, height) - 1) / 2) + "], got " +
         std::to_string(radius));
  if (!(eps > 0.0f) || !std::isfinite(eps)) fail("eps must be a positive number");
  if (lr_tolerance < 0) fail("lr-tolerance must be >= 0");
  if (threads < 1 || threads > 64) fail("threads must be in [1, 64]");
  if (subsample != 1 && subsample != 2) fail("subsample must be 1 or 2, got " + std::to_string(subsample));
  if (median_radius < 0 || median_radius > 32) fail("median radius must be in [0, 32]");
  if (!(median_sigma_space > 0) || !(median_sigma_colour > 0)) fail("median sigmas must be positive");
  if (aggregation == Aggregation::semiglobal) semi_global_config().validate();
}

SemiGlobalConfig StereoConfig::semi_global_config() const {
  SemiGlobalConfig s = semi_global;
  s.width = width;
  s.height = height;
  s.num_disparities = num_disparities;
  s.threads = threads;
  return s;
}

int grid_radius(const StereoConfig& c) {
  return std::max(1, (c.radius + c.subsample / 2) / c.subsample);
}

AggregationConfig aggregation_config(const StereoConfig& c, int guide_channels) {
  AggregationConfig a;
  a.width = c.width;
  a.height = c.height;
  a.num_disparities = c.num_disparities;
  a.radius = grid_radius(c);
  a.subsample = c.subsample;
  a.guide_channels = guide_channels;
  a.threads = c.threads;
  a.cache_budget = c.cache_budget;
  a.worker_cpus = c.worker_cpus;
  return a;
}

namespace {

constexpr float kInvalid = -1.0f;

}  // namespace

// Winner-take-all on each aggregated row: left winner with sub-pixel refinement and
// confidence inputs, and the right view's winner along the volume's diagonals.
class TraditionalStereo::WinnerSink final : public AggregatedRowSink {
 public:
  explicit WinnerSink(TraditionalStereo& s) : s_(s) {}

  void consume(int y, int x0, int n, const float* q) override {
    const int num = s_.config_.num_disparities, dmin = s_.config_.min_disparity;
    const int W = s_.config_.width;
    int16_t* bk = s_.best_k_.row(y) + x0;
    float* best = s_.best_cost_.row(y) + x0;
    float* second = s_.second_cost_.row(y) + x0;
    // Right pixel x - dmin - k sits at slot W - 1 - (x - dmin - k) of its row.
    simd::wta_neon(q, n, num, bk, best, second, s_.right_keys_.row(y) + (W - 1 - x0 + dmin));
    float* disparity = s_.result_.raw_disparity.row(y) + x0;
    for (int i = 0; i < n; ++i) {
      const float* c = q + static_cast<std::ptrdiff_t>(i) * num;
      const int k = bk[i];
      float offset = 0.0f;
      if (k > 0 && k < num - 1) {
        const float denom = c[k - 1] + c[k + 1] - 2.0f * c[k];
        if (denom > 0.0f) offset = std::clamp((c[k - 1] - c[k + 1]) / (2.0f * denom), -0.5f, 0.5f);
      }
      disparity[i] = static_cast<float>(dmin + k) + offset;
    }
  }

 private:
  TraditionalStereo& s_;
};

TraditionalStereo::TraditionalStereo(const StereoConfig& config)
    : config_(validated(config)),
      region_(Rect::whole(config.width, config.height)),
      left_grey_(config.width, config.height, 1),
      right_grey_(config.width, config.height, 1),
      census_(config.width, config.height, config.census, config.min_disparity, config.num_disparities, config.reach(),
              config.aggregation == Aggregation::semiglobal ? 1 : config.subsample),
      guide_(config.width, config.height, config.guide == GuideKind::rgb ? 3 : 1, grid_radius(config), config.eps,
             config.subsample),
      aggregation_(aggregation_config(config, config.guide == GuideKind::rgb ? 3 : 1)),
      best_k_(config.width, config.height, 1),
      best_cost_(config.width, config.height, 1),
      second_cost_(config.width, config.height, 1),
      right_keys_(config.width + config.reach(), config.height, 1),
      filled_(config.width, config.height, 1),
      sink_(std::make_unique<WinnerSink>(*this)) {
  config_.max_disparity = config.reach();  // the buffers' limit, whatever the window does
  if (config.aggregation == Aggregation::semiglobal)
    semi_global_ = std::make_unique<SemiGlobalAggregation>(config.semi_global_config());
  const int w = config.width, h = config.height;
  // Quarter-pixel bins over the search range; weight tables for the median.
  median_bins_.assign((static_cast<std::size_t>(config.num_disparities) * 4 + 1) * config.threads, 0.0f);
  const int mr = config.median_radius;
  space_weight_.resize(static_cast<std::size_t>(2 * mr + 1) * (2 * mr + 1));
  for (int dy = -mr; dy <= mr; ++dy)
    for (int dx = -mr; dx <= mr; ++dx)
      space_weight_[(dy + mr) * (2 * mr + 1) + dx + mr] =
          std::exp(-float(dx * dx + dy * dy) / (config.median_sigma_space * config.median_sigma_space));
  const float sc = config.median_sigma_colour * 255.0f;
  colour_weight_.resize(3 * 255 + 1);
  for (std::size_t d = 0; d < colour_weight_.size(); ++d) colour_weight_[d] = std::exp(-float(d * d) / (sc * sc));
  result_.disparity = ImageF32(w, h, 1);
  result_.raw_disparity = ImageF32(w, h, 1);
  result_.occluded = ImageU8(w, h, 1);
  result_.unstable = ImageU8(w, h, 1);
  result_.confidence = ImageF32(w, h, 1);
  result_.right_disparity = ImageF32(w, h, 1);
}

TraditionalStereo::~TraditionalStereo() = default;

void TraditionalStereo::set_window(int d, int num) {
  census_.set_window(d, num);  // checks it: its limits are this configuration's
  config_.min_disparity = d;
  config_.num_disparities = num;
}

void TraditionalStereo::set_region(const Rect& region) {
  check_region(region, config_.width, config_.height, "stereo");
  region_ = region;
}

// Outside a region no stage writes, so last frame's values must not stay there.
void TraditionalStereo::invalidate_outputs() {
  for (ImageF32* im : {&result_.disparity, &result_.raw_disparity, &result_.right_disparity})
    std::fill(im->pixels.begin(), im->pixels.end(), kInvalid);
  std::fill(result_.occluded.pixels.begin(), result_.occluded.pixels.end(), std::uint8_t{255});
  std::fill(result_.unstable.pixels.begin(), result_.unstable.pixels.end(), std::uint8_t{255});
  std::fill(result_.confidence.pixels.begin(), result_.confidence.pixels.end(), 0.0f);
}

const StereoResult& TraditionalStereo::compute(const ImageU8& left, const ImageU8& right) {
  const StereoConfig& c = config_;
  for (const ImageU8* im : {&left, &right}) {
    if (im->width != c.width || im->height != c.height)
      throw Error("stereo: expected " + std::to_string(c.width) + "x" + std::to_string(c.height) + " images, got " +
                  std::to_string(im->width) + "x" + std::to_string(im->height));
    if (im->channels != 1 && im->channels != 3) throw Error("stereo: images must be grey or RGB");
  }
  if (left.channels != right.channels) throw Error("stereo: left and right differ in channels");
  if (c.guide == GuideKind::rgb && left.channels != 3) throw Error("stereo: an RGB guide needs colour images");
  to_grey(left, left_grey_);
  to_grey(right, right_grey_);
  census_.compute(left_grey_, right_grey_, aggregation_.pool());
  std::fill(right_keys_.pixels.begin(), right_keys_.pixels.end(), simd::kNoRightMatch);
  if (region_ != Rect::whole(c.width, c.height)) invalidate_outputs();
  if (!semi_global_) guide_.compute(c.guide == GuideKind::rgb ? left : left_grey_);
  aggregate(census_, *sink_);
  ThreadPool& pool = aggregation_.pool();
  auto finish = [&](int b, int) {
    const int rows = region_.height();
    const int y0 = region_.y0 + rows * b / pool.size(), y1 = region_.y0 + rows * (b + 1) / pool.size();
    check_consistency(y0, y1);
    if (c.fill_holes) fill_holes(y0, y1);
  };
  pool.run(pool.size(), finish);
  if (!c.fill_holes)
    result_.disparity.pixels = result_.raw_disparity.pixels;
  else if (c.median_radius > 0)
    weighted_median(left);
  return result_;
}

void TraditionalStereo::aggregate(const CostSource& costs, AggregatedRowSink& sink, const ImageU8* edges) {
  if (semi_global_)
    semi_global_->run(costs, sink, region_, pool(), edges);
  else
    aggregation_.run(costs, guide_, sink, region_);
}

void TraditionalStereo::check_consistency(int y0, int y1) {
  const StereoConfig& c = config_;
  const int W = c.width, dmin = c.min_disparity;
  for (int y = y0; y < y1; ++y) {
    const int16_t* bk = best_k_.row(y);
    const uint32_t* keys = right_keys_.row(y);
    float* right = result_.right_disparity.row(y);
    for (int xr = 0; xr < W; ++xr) {
      const uint32_t key = keys[W - 1 - xr];
      right[xr] = key != simd::kNoRightMatch ? static_cast<float>(dmin + static_cast<int>(key & 0xffu)) : kInvalid;
    }
    uint8_t* occ = result_.occluded.row(y);
    uint8_t* uns = result_.unstable.row(y);
    float* conf = result_.confidence.row(y);
    const float* best = best_cost_.row(y);
    const float* second = second_cost_.row(y);
    float* raw = result_.raw_disparity.row(y);
    for (int x = region_.x0; x < region_.x1; ++x) {
      const int d = dmin + bk[x];
      const int xr = x - d;
      bool consistent = xr >= 0;
      if (consistent) consistent = std::abs(right[xr] - static_cast<float>(d)) <= c.lr_tolerance;
      if (x - dmin < 0) raw[x] = kInvalid;
      occ[x] = consistent ? 0 : 255;
      const float m1 = best[x], m2 = second[x];
      float confidence = 1.0f;
      if (std::isfinite(m2)) confidence = m2 != 0.0f ? std::abs((m1 - m2) / m2) : 0.0f;
      conf[x] = confidence;
      uns[x] = confidence < c.unstable_below ? 255 : 0;
    }
  }
}

// Occluded pixels take the farther (smaller) of the nearest consistent disparities to
// their left and right on the same row: occlusions belong to the background. A run that
// reaches a region's edge inside the image stays invalid: its farther side is unknown.
// (Left of the minimum disparity every pixel is occluded, so a region starting there cuts
// nothing off.)
void TraditionalStereo::fill_holes(int y0, int y1) {
  const int x0 = region_.x0, x1 = region_.x1, W = config_.width;
  for (int y = y0; y < y1; ++y) {
    const float* raw = result_.raw_disparity.row(y);
    const uint8_t* occ = result_.occluded.row(y);
    float* out = result_.disparity.row(y);
    float last = kInvalid;
    for (int x = x0; x < x1; ++x) {
      if (!occ[x]) last = raw[x];
      out[x] = occ[x] ? last : raw[x];
    }
    float next = kInvalid;
    for (int x = x1 - 1; x >= x0; --x) {
      if (!occ[x]) {
        next = raw[x];
        continue;
      }
      if (next >= 0.0f && (out[x] < 0.0f || next < out[x])) out[x] = next;
    }
    if (x0 > config_.min_disparity)
      for (int x = x0; x < x1 && occ[x]; ++x) out[x] = kInvalid;
    if (x1 < W)
      for (int x = x1 - 1; x >= x0 && occ[x]; --x) out[x] = kInvalid;
  }
}

// Each filled pixel takes the weighted median of the filled map around it; weights fall
// with distance and with colour difference (L1 over the channels) to the centre. Pixels
// left of the search range (x < min disparity) have no match to refine and are skipped.
void TraditionalStereo::weighted_median(const ImageU8& left) {
  const StereoConfig& c = config_;
  const int W = c.width, H = c.height, mr = c.median_radius, C = left.channels;
  const float dmin = static_cast<float>(c.min_disparity);
  const int bins = c.num_disparities * 4 + 1;
  filled_.pixels = result_.disparity.pixels;
  ThreadPool& pool = aggregation_.pool();
  const int rows = region_.height();
  auto band = [&](int b, int worker) {
    float* hist = median_bins_.data() + static_cast<std::size_t>(worker) * bins;
    for (int y = region_.y0 + rows * b / pool.size(); y < region_.y0 + rows * (b + 1) / pool.size(); ++y) {
      const uint8_t* occ = result_.occluded.row(y);
      for (int x = std::max(c.min_disparity, region_.x0); x < region_.x1; ++x) {
        if (!occ[x] || filled_.at(x, y) < 0) continue;  // a hole that filling left stays one
        std::fill_n(hist, bins, 0.0f);
        const uint8_t* centre = left.row(y) + x * C;
        float total = 0;
        for (int yy = std::max(0, y - mr); yy <= std::min(H - 1, y + mr); ++yy) {
          const float* d = filled_.row(yy);
          const uint8_t* px = left.row(yy);
          const float* sw = &space_weight_[(yy - y + mr) * (2 * mr + 1) + mr - x];
          for (int xx = std::max(0, x - mr); xx <= std::min(W - 1, x + mr); ++xx) {
            if (d[xx] < 0) continue;
            int diff = 0;
            for (int ch = 0; ch < C; ++ch) diff += std::abs(px[xx * C + ch] - centre[ch]);
            const float wgt = sw[xx] * colour_weight_[diff * 3 / C];
            hist[std::min(static_cast<int>((d[xx] - dmin) * 4.0f + 0.5f), bins - 1)] += wgt;
            total += wgt;
          }
        }
        if (total <= 0) continue;
        float acc = 0;
        int bin = 0;
        while (bin < bins - 1 && (acc += hist[bin]) < 0.5f * total) ++bin;
        result_.disparity.at(x, y) = dmin + 0.25f * static_cast<float>(bin);
      }
    }
  };
  pool.run(pool.size(), band);
}

void TraditionalStereo::account(BufferList& buffers) const {
  buffers.add("grey pair", heap_bytes(left_grey_) + heap_bytes(right_grey_));
  {
    auto section = buffers.section("census");
    census_.account(buffers);
  }
  {
    auto section = buffers.section("guide");
    guide_.account(buffers);
  }
  {
    auto section = buffers.section("guided aggregation");
    aggregation_.account(buffers);
  }
  if (semi_global_) {
    auto section = buffers.section("semi-global");
    semi_global_->account(buffers);
  }
  const StereoResult& r = result_;
  buffers.add("results", heap_bytes(r.disparity) + heap_bytes(r.raw_disparity) + heap_bytes(r.occluded) +
                             heap_bytes(r.unstable) + heap_bytes(r.confidence) + heap_bytes(r.right_disparity));
  buffers.add("winners", heap_bytes(best_k_) + heap_bytes(best_cost_) + heap_bytes(second_cost_) +
                             heap_bytes(right_keys_) + heap_bytes(filled_));
  buffers.add("median weights", heap_bytes(median_bins_) + heap_bytes(space_weight_) + heap_bytes(colour_weight_));
}

}  // namespace sh

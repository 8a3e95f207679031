#include "stereo/guided_aggregation.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "simd/guided_kernels.hpp"

namespace sh {

struct GuidedAggregation::Worker {
  std::vector<std::vector<std::uint16_t>> cost_ring;  // ring row -> [n1][num]
  std::vector<int> cost_ring_row;                     // image row held, -1 for none
  std::vector<std::vector<std::uint32_t>> sums;       // C + 1 planes [n1][num]
  std::vector<std::vector<std::vector<float>>> ring;  // ring row, plane -> [n2][num]
  std::vector<std::vector<float>> column_sums;        // C + 1 planes [n2][num]
  std::vector<float> output;                          // [full-resolution tile][num]
  // Subsampled filter: box sums of the previous and current grid row, and their midpoint.
  std::vector<std::vector<float>> box_previous, box_current, box_midpoint;  // C + 1 planes
};

struct GuidedAggregation::Pass {
  const CostSource* costs;
  const GuideStatistics* guide;
  AggregatedRowSink* sink;
  Rect region;  // full resolution
};

namespace {

template <typename T>
std::vector<T*> pointers(std::vector<std::vector<T>>& planes) {
  std::vector<T*> p;
  for (auto& v : planes) p.push_back(v.data());
  return p;
}

}  // namespace

void check_region(const Rect& region, int width, int height, const char* who) {
  if (region.empty() || region.x0 < 0 || region.y0 < 0 || region.x1 > width || region.y1 > height)
    throw Error(std::string(who) + ": region [" + std::to_string(region.x0) + ", " + std::to_string(region.x1) +
                ") x [" + std::to_string(region.y0) + ", " + std::to_string(region.y1) + ") is empty or leaves the " +
                std::to_string(width) + "x" + std::to_string(height) + " image");
}

GuidedAggregation::GuidedAggregation(const AggregationConfig& config)
    : config_(config), pool_(std::max(1, config.threads)) {
  const int r = config.radius, num = config.num_disparities, C = config.guide_channels;
  if (config.width <= 0 || config.height <= 0) throw Error("aggregation: empty image");
  if (num <= 0 || num % 16 != 0) throw Error("aggregation: disparities must be a multiple of 16");
  if (r < 1) throw Error("aggregation: radius must be at least 1");
  if (C != 1 && C != 3) throw Error("aggregation: guide must have 1 or 3 channels");
  const int s = config.subsample;
  if (s != 1 && s != 2) throw Error("aggregation: subsample must be 1 or 2");
  grid_width_ = (config.width + s - 1) / s;
  grid_height_ = (config.height + s - 1) / s;
  ring_rows_ = 2 * r + 2;
  const std::size_t per_column =
      static_cast<std::size_t>(ring_rows_) * num * (sizeof(float) * (C + 1) + sizeof(std::uint16_t));
  const int fit = static_cast<int>(config.cache_budget / per_column) - 2 * r;
  tile_width_ = std::clamp(fit, 16, grid_width_);
  // Equal tiles: no narrow last tile paying the full halo.
  const int tiles = (grid_width_ + tile_width_ - 1) / tile_width_;
  tile_width_ = (grid_width_ + tiles - 1) / tiles;

  // The subsampled filter also needs the grid column right of the tile.
  const int extra = s > 1 ? 1 : 0;
  const int n1 = tile_width_ + extra + 4 * r, n2 = tile_width_ + extra + 2 * r;
  zero_costs_.assign(static_cast<std::size_t>(n1) * num, 0);
  zero_coefficients_.assign(static_cast<std::size_t>(n2) * num, 0.0f);
  for (int t = 0; t < pool_.size(); ++t) {
    auto w = std::make_unique<Worker>();
    w->cost_ring.assign(ring_rows_, std::vector<std::uint16_t>(static_cast<std::size_t>(n1) * num));
    w->cost_ring_row.assign(ring_rows_, -1);
    w->sums.assign(C + 1, std::vector<std::uint32_t>(static_cast<std::size_t>(n1) * num));
    w->ring.assign(ring_rows_,
                   std::vector<std::vector<float>>(C + 1, std::vector<float>(static_cast<std::size_t>(n2) * num)));
    w->column_sums.assign(C + 1, std::vector<float>(static_cast<std::size_t>(n2) * num));
    w->output.assign(static_cast<std::size_t>(tile_width_) * s * num, 0.0f);
    if (s > 1)
      for (auto* planes : {&w->box_previous, &w->box_current, &w->box_midpoint})
        planes->assign(C + 1, std::vector<float>(static_cast<std::size_t>(tile_width_ + 1) * num));
    workers_.push_back(std::move(w));
  }
}

GuidedAggregation::~GuidedAggregation() = default;

void GuidedAggregation::run(const CostSource& costs, const GuideStatistics& guide, AggregatedRowSink& sink) {
  run(costs, guide, sink, Rect::whole(config_.width, config_.height));
}

void GuidedAggregation::run(const CostSource& costs, const GuideStatistics& guide, AggregatedRowSink& sink,
                            const Rect& region) {
  const AggregationConfig& c = config_;
  check_region(region, c.width, c.height, "aggregation");
  const int num = costs.num_disparities();
  if (costs.width() != c.width || costs.height() != c.height || num <= 0 || num % 16 != 0 || num > c.num_disparities)
    throw Error("aggregation: cost volume does not match the configuration");
  if (guide.width() != c.width || guide.height() != c.height || guide.channels() != c.guide_channels ||
      guide.radius() != c.radius || guide.subsample() != c.subsample)
    throw Error("aggregation: guide statistics do not match the configuration");
  const Pass pass{&costs, &guide, &sink, region};
  // The grid cells that cover the region.
  const int s = c.subsample;
  const int gx0 = region.x0 / s, gx1 = (region.x1 + s - 1) / s;
  const int gy0 = region.y0 / s, rows = (region.y1 + s - 1) / s - gy0;
  const int bands = pool_.size();
  auto band = [&](int b, int worker) {
    const int y0 = gy0 + rows * b / bands, y1 = gy0 + rows * (b + 1) / bands;
    if (y1 > y0) run_band(pass, y0, y1, gx0, gx1, *workers_[worker]);
  };
  pool_.run(bands, band);
}

void GuidedAggregation::run_band(const Pass& pass, int y0, int y1, int x0, int x1, Worker& w) {
  // Equal tiles, none wider than the buffers' (as in the constructor).
  const int tiles = (x1 - x0 + tile_width_ - 1) / tile_width_, width = (x1 - x0 + tiles - 1) / tiles;
  for (int tx = x0; tx < x1; tx += width) run_tile(pass, y0, y1, tx, std::min(x1, tx + width), w);
}

// Grid rows [y0, y1) of grid columns [x0, x1). Coefficient rows (a, b) are made for rows
// [y0 - r, y1 + r) clamped to the grid and kept in a ring of 2r + 2 rows; replicated
// borders follow from clamping every row and column index. Subsampled, grid row y gives
// full-resolution rows 2y and 2y + 1; the latter needs grid row y + 1, so one more grid
// row (and column) is filtered.
void GuidedAggregation::run_tile(const Pass& pass, int y0, int y1, int x0, int x1, Worker& w) {
  const int s = config_.subsample, W = grid_width_, H = grid_height_, r = config_.radius;
  const int num = pass.costs->num_disparities(), C = config_.guide_channels;
  const int tw = x1 - x0 + (s > 1 ? 1 : 0);  // grid columns filtered
  const int n1 = tw + 4 * r, n2 = tw + 2 * r;
  const int c1_first = x0 - 2 * r;  // image column of sums column 0
  const int c2_first = x0 - r;      // image column of coefficient column 0
  const std::ptrdiff_t slot = num;
  auto clamp_row = [&](int y) { return std::clamp(y, 0, H - 1); };

  // Each cost row is computed once per tile and kept while the window needs it.
  std::fill(w.cost_ring_row.begin(), w.cost_ring_row.end(), -1);
  auto cost_row = [&](int y) {
    const int at = y % ring_rows_;
    std::uint16_t* out = w.cost_ring[at].data();
    if (w.cost_ring_row[at] == y) return out;
    w.cost_ring_row[at] = y;
    const int lo = std::max(0, c1_first), hi = std::min(W, x0 + tw + 2 * r);
    pass.costs->row(s * y, s * lo, s, hi - lo, out + (lo - c1_first) * slot);
    for (int i = 0; i < lo - c1_first; ++i)
      std::memcpy(out + i * slot, out + (lo - c1_first) * slot, slot * sizeof(std::uint16_t));
    for (int i = hi - c1_first; i < n1; ++i)
      std::memcpy(out + i * slot, out + (hi - 1 - c1_first) * slot, slot * sizeof(std::uint16_t));
    return out;
  };
  auto guide_row = [&](int y) { return pass.guide->padded_row(y) + x0 * C; };

  std::uint32_t* sums[4];
  for (int q = 0; q <= C; ++q) sums[q] = w.sums[q].data();
  float* column_sums[4];
  for (int q = 0; q <= C; ++q) column_sums[q] = w.column_sums[q].data();
  auto ring_planes = [&](int y, float** planes) {
    auto& row = w.ring[y % ring_rows_];
    for (int q = 0; q <= C; ++q) planes[q] = row[q].data();
  };

  auto update = C == 1 ? simd::vsum_update_neon<1> : simd::vsum_update_neon<3>;
  auto coefficient_row = [&](int yc, bool first) {
    if (first) {
      for (int q = 0; q <= C; ++q) std::fill_n(sums[q], static_cast<std::size_t>(n1) * num, 0u);
      for (int t = -r; t <= r; ++t) {
        const int y = clamp_row(yc + t);
        update(cost_row(y), zero_costs_.data(), guide_row(y), guide_row(y), n1, num, sums);
      }
    } else {
      const int y_in = clamp_row(yc + r), y_out = clamp_row(yc - r - 1);
      const std::uint16_t* stale = cost_row(y_out);  // y_in - y_out < ring rows: own slots
      update(cost_row(y_in), stale, guide_row(y_in), guide_row(y_out), n1, num, sums);
    }
    float* planes[4];
    ring_planes(yc, planes);
    const float* consts = pass.guide->constants_row(yc) + x0 * simd::guide_constant_stride(C);
    if (C == 1)
      simd::box_coefficients_neon<1>(sums, n2, r, num, consts, planes, planes[1]);
    else
      simd::box_coefficients_neon<3>(sums, n2, r, num, consts, planes, planes[3]);
    // Outside the image the coefficients repeat the border column's.
    const int lo = std::max(0, -c2_first), hi = std::min(n2, W - c2_first);
    for (int q = 0; q <= C; ++q) {
      for (int j = 0; j < lo; ++j) std::memcpy(planes[q] + j * slot, planes[q] + lo * slot, slot * sizeof(float));
      for (int j = hi; j < n2; ++j)
        std::memcpy(planes[q] + j * slot, planes[q] + (hi - 1) * slot, slot * sizeof(float));
    }
  };

  const int y_end = s > 1 ? std::min(H, y1 + 1) : y1;  // grid rows filtered
  const int ya = std::max(0, y0 - r), yz = std::min(H - 1, y_end - 1 + r);
  const int count = n2 * num;
  const int full_x0 = s * x0, full_n = std::min(config_.width, s * x1) - full_x0;
  float* box_prev[4];
  float* box_cur[4];
  float* box_mid[4];
  if (s > 1)
    for (int q = 0; q <= C; ++q) {
      box_prev[q] = w.box_previous[q].data();
      box_cur[q] = w.box_current[q].data();
      box_mid[q] = w.box_midpoint[q].data();
    }
  // The sink sees the region's part of each row, and no row outside it (the bands hold
  // only the region's grid rows; subsampled, their first and last may give one more).
  const Rect& region = pass.region;
  const int out_x0 = std::max(region.x0, s * x0), out_x1 = std::min(region.x1, s * x1);
  auto deliver = [&](int y_full) {
    if (out_x1 > out_x0)
      pass.sink->consume(y_full, out_x0, out_x1 - out_x0, w.output.data() + (out_x0 - s * x0) * slot);
  };
  auto emit = [&](int y_full, const float* const* grid_sums) {
    if (y_full < region.y0 || y_full >= region.y1) return;
    const float* gains = pass.guide->gains_row(y_full) + full_x0 * C;
    if (C == 1)
      simd::upsample_output_neon<1>(grid_sums, full_n, num, gains, w.output.data());
    else
      simd::upsample_output_neon<3>(grid_sums, full_n, num, gains, w.output.data());
    deliver(y_full);
  };

  int next = ya;
  for (int yo = y0; yo < y_end; ++yo) {
    for (const int need = std::min(yz, yo + r); next <= need; ++next) coefficient_row(next, next == ya);
    float* fresh[4];
    float* stale[4];
    if (yo == y0) {
      for (int q = 0; q <= C; ++q) std::fill_n(column_sums[q], count, 0.0f);
      for (int t = -r; t <= r; ++t) {
        ring_planes(clamp_row(yo + t), fresh);
        for (int q = 0; q <= C; ++q) simd::fsum_update_neon(fresh[q], zero_coefficients_.data(), count, column_sums[q]);
      }
    } else {
      ring_planes(clamp_row(yo + r), fresh);
      ring_planes(clamp_row(yo - r - 1), stale);
      for (int q = 0; q <= C; ++q) simd::fsum_update_neon(fresh[q], stale[q], count, column_sums[q]);
    }
    if (s == 1) {
      const float* gains = pass.guide->gains_row(yo) + x0 * C;
      if (C == 1)
        simd::box_output_neon<1>(column_sums, column_sums[1], tw, r, num, gains, w.output.data());
      else
        simd::box_output_neon<3>(column_sums, column_sums[3], tw, r, num, gains, w.output.data());
      deliver(yo);
      continue;
    }
    std::swap_ranges(box_prev, box_prev + C + 1, box_cur);
    simd::box_sums_neon(column_sums, C + 1, tw, r, num, box_cur);
    if (x1 == W)  // past the grid's last column the sums repeat it, as past its last row
      for (int q = 0; q <= C; ++q)
        std::memcpy(box_cur[q] + (tw - 1) * slot, box_cur[q] + (tw - 2) * slot, slot * sizeof(float));
    if (yo > y0) {  // full row 2 yo - 1 lies halfway between grid rows yo - 1 and yo
      for (int q = 0; q <= C; ++q) simd::midpoint_neon(box_prev[q], box_cur[q], tw * num, box_mid[q]);
      emit(2 * yo - 1, box_mid);
    }
    if (yo < y1) emit(2 * yo, box_cur);
  }
  // The last grid row has no successor: its odd full row repeats it.
  if (s > 1 && y1 == H) emit(2 * H - 1, box_cur);
}

}  // namespace sh

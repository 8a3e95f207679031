#include "stereo/guided_aggregation.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#include "core/buffer_list.hpp"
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

  std::size_t bytes() const {
    return heap_bytes(cost_ring) + heap_bytes(cost_ring_row) + heap_bytes(sums) + heap_bytes(ring) +
           heap_bytes(column_sums) + heap_bytes(output) + heap_bytes(box_previous) + heap_bytes(box_current) +
           heap_bytes(box_midpoint);
  }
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
    : config_(config), pool_(std::max(1, config.threads), config.worker_cpus) {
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

void GuidedAggregation::account(BufferList& buffers) const {
  std::size_t rings = 0;
  for (const auto& w : workers_) rings += w->bytes();
  buffers.add("workers' tile rings", rings);
  buffers.add("zero rows", heap_bytes(zero_costs_) + heap_bytes(zero_coefficients_));
}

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
class GuidedAggregation::TileSweep {
 public:
  TileSweep(const GuidedAggregation& aggregation, const Pass& pass, int y0, int y1, int x0, int x1, Worker& w);
  void run();

 private:
  int clamp_row(int y) const { return std::clamp(y, 0, H_ - 1); }
  const std::uint16_t* cost_row(int y);
  const std::uint8_t* guide_row(int y) const { return pass_.guide->padded_row(y) + x0_ * C_; }
  void ring_planes(int y, float** planes) const;
  void update_cost_sums(int yc, bool first);
  void coefficient_row(int yc, bool first);
  void update_column_sums(int yo);
  void output_row(int yo);
  void subsampled_rows(int yo);
  void deliver(int y_full);
  void emit(int y_full, const float* const* grid_sums);

  const GuidedAggregation& aggregation_;
  const Pass& pass_;
  Worker& w_;
  const int y0_, y1_, x0_, x1_;
  const int s_, W_, H_, r_, num_, C_;
  const int tw_;        // grid columns filtered
  const int n1_, n2_;   // columns of the cost sums and of the coefficients
  const int c1_first_;  // image column of sums column 0
  const int c2_first_;  // image column of coefficient column 0
  const std::ptrdiff_t slot_;
  decltype(&simd::vsum_update_neon<1>) update_;
  std::uint32_t* sums_[4];
  float* column_sums_[4];
  const int y_end_;    // grid rows filtered
  const int ya_, yz_;  // the first and last coefficient rows
  const int count_;
  const int full_x0_, full_n_;
  // The sink sees the region's part of each row, and no row outside it (the bands hold
  // only the region's grid rows; subsampled, their first and last may give one more).
  const int out_x0_, out_x1_;
  float* box_prev_[4];
  float* box_cur_[4];
  float* box_mid_[4];
};

GuidedAggregation::TileSweep::TileSweep(const GuidedAggregation& aggregation, const Pass& pass, int y0, int y1, int x0,
                                        int x1, Worker& w)
    : aggregation_(aggregation),
      pass_(pass),
      w_(w),
      y0_(y0),
      y1_(y1),
      x0_(x0),
      x1_(x1),
      s_(aggregation.config_.subsample),
      W_(aggregation.grid_width_),
      H_(aggregation.grid_height_),
      r_(aggregation.config_.radius),
      num_(pass.costs->num_disparities()),
      C_(aggregation.config_.guide_channels),
      tw_(x1 - x0 + (s_ > 1 ? 1 : 0)),
      n1_(tw_ + 4 * r_),
      n2_(tw_ + 2 * r_),
      c1_first_(x0 - 2 * r_),
      c2_first_(x0 - r_),
      slot_(num_),
      update_(C_ == 1 ? simd::vsum_update_neon<1> : simd::vsum_update_neon<3>),
      y_end_(s_ > 1 ? std::min(H_, y1 + 1) : y1),
      ya_(std::max(0, y0 - r_)),
      yz_(std::min(H_ - 1, y_end_ - 1 + r_)),
      count_(n2_ * num_),
      full_x0_(s_ * x0),
      full_n_(std::min(aggregation.config_.width, s_ * x1) - full_x0_),
      out_x0_(std::max(pass.region.x0, s_ * x0)),
      out_x1_(std::min(pass.region.x1, s_ * x1)) {
  for (int q = 0; q <= C_; ++q) sums_[q] = w.sums[q].data();
  for (int q = 0; q <= C_; ++q) column_sums_[q] = w.column_sums[q].data();
  if (s_ > 1)
    for (int q = 0; q <= C_; ++q) {
      box_prev_[q] = w.box_previous[q].data();
      box_cur_[q] = w.box_current[q].data();
      box_mid_[q] = w.box_midpoint[q].data();
    }
}

void GuidedAggregation::TileSweep::run() {
  // Each cost row is computed once per tile and kept while the window needs it.
  std::fill(w_.cost_ring_row.begin(), w_.cost_ring_row.end(), -1);
  int next = ya_;
  for (int yo = y0_; yo < y_end_; ++yo) {
    for (const int need = std::min(yz_, yo + r_); next <= need; ++next) coefficient_row(next, next == ya_);
    update_column_sums(yo);
    if (s_ == 1)
      output_row(yo);
    else
      subsampled_rows(yo);
  }
  // The last grid row has no successor: its odd full row repeats it.
  if (s_ > 1 && y1_ == H_) emit(2 * H_ - 1, box_cur_);
}

// Grid row y's costs, from the ring if it holds them; columns outside the image repeat
// the border column's.
const std::uint16_t* GuidedAggregation::TileSweep::cost_row(int y) {
  const int at = y % aggregation_.ring_rows_;
  std::uint16_t* out = w_.cost_ring[at].data();
  if (w_.cost_ring_row[at] == y) return out;
  w_.cost_ring_row[at] = y;
  const int lo = std::max(0, c1_first_), hi = std::min(W_, x0_ + tw_ + 2 * r_);
  pass_.costs->row(s_ * y, s_ * lo, s_, hi - lo, out + (lo - c1_first_) * slot_);
  for (int i = 0; i < lo - c1_first_; ++i)
    std::memcpy(out + i * slot_, out + (lo - c1_first_) * slot_, slot_ * sizeof(std::uint16_t));
  for (int i = hi - c1_first_; i < n1_; ++i)
    std::memcpy(out + i * slot_, out + (hi - 1 - c1_first_) * slot_, slot_ * sizeof(std::uint16_t));
  return out;
}

// The C + 1 coefficient planes of grid row y in the ring.
void GuidedAggregation::TileSweep::ring_planes(int y, float** planes) const {
  auto& row = w_.ring[y % aggregation_.ring_rows_];
  for (int q = 0; q <= C_; ++q) planes[q] = row[q].data();
}

// The vertical sums of costs (and guide times costs) over rows yc - r .. yc + r: from
// scratch for the first row, else the row entering the window in, the one leaving out.
void GuidedAggregation::TileSweep::update_cost_sums(int yc, bool first) {
  if (first) {
    for (int q = 0; q <= C_; ++q) std::fill_n(sums_[q], static_cast<std::size_t>(n1_) * num_, 0u);
    for (int t = -r_; t <= r_; ++t) {
      const int y = clamp_row(yc + t);
      update_(cost_row(y), aggregation_.zero_costs_.data(), guide_row(y), guide_row(y), n1_, num_, sums_);
    }
  } else {
    const int y_in = clamp_row(yc + r_), y_out = clamp_row(yc - r_ - 1);
    const std::uint16_t* stale = cost_row(y_out);  // y_in - y_out < ring rows: own slots
    update_(cost_row(y_in), stale, guide_row(y_in), guide_row(y_out), n1_, num_, sums_);
  }
}

// Coefficient row yc (a, b) into the ring.
void GuidedAggregation::TileSweep::coefficient_row(int yc, bool first) {
  update_cost_sums(yc, first);
  float* planes[4];
  ring_planes(yc, planes);
  const float* consts = pass_.guide->constants_row(yc) + x0_ * simd::guide_constant_stride(C_);
  if (C_ == 1)
    simd::box_coefficients_neon<1>(sums_, n2_, r_, num_, consts, planes, planes[1]);
  else
    simd::box_coefficients_neon<3>(sums_, n2_, r_, num_, consts, planes, planes[3]);
  // Outside the image the coefficients repeat the border column's.
  const int lo = std::max(0, -c2_first_), hi = std::min(n2_, W_ - c2_first_);
  for (int q = 0; q <= C_; ++q) {
    for (int j = 0; j < lo; ++j) std::memcpy(planes[q] + j * slot_, planes[q] + lo * slot_, slot_ * sizeof(float));
    for (int j = hi; j < n2_; ++j)
      std::memcpy(planes[q] + j * slot_, planes[q] + (hi - 1) * slot_, slot_ * sizeof(float));
  }
}

// The vertical sums of the coefficients over rows yo - r .. yo + r.
void GuidedAggregation::TileSweep::update_column_sums(int yo) {
  float* fresh[4];
  float* stale[4];
  if (yo == y0_) {
    for (int q = 0; q <= C_; ++q) std::fill_n(column_sums_[q], count_, 0.0f);
    for (int t = -r_; t <= r_; ++t) {
      ring_planes(clamp_row(yo + t), fresh);
      for (int q = 0; q <= C_; ++q)
        simd::fsum_update_neon(fresh[q], aggregation_.zero_coefficients_.data(), count_, column_sums_[q]);
    }
  } else {
    ring_planes(clamp_row(yo + r_), fresh);
    ring_planes(clamp_row(yo - r_ - 1), stale);
    for (int q = 0; q <= C_; ++q) simd::fsum_update_neon(fresh[q], stale[q], count_, column_sums_[q]);
  }
}

// Not subsampled: row yo's output from the column sums.
void GuidedAggregation::TileSweep::output_row(int yo) {
  const float* gains = pass_.guide->gains_row(yo) + x0_ * C_;
  if (C_ == 1)
    simd::box_output_neon<1>(column_sums_, column_sums_[1], tw_, r_, num_, gains, w_.output.data());
  else
    simd::box_output_neon<3>(column_sums_, column_sums_[3], tw_, r_, num_, gains, w_.output.data());
  deliver(yo);
}

// Subsampled: grid row yo's box sums give full rows 2 yo - 1 (with grid row yo - 1) and 2 yo.
void GuidedAggregation::TileSweep::subsampled_rows(int yo) {
  std::swap_ranges(box_prev_, box_prev_ + C_ + 1, box_cur_);
  simd::box_sums_neon(column_sums_, C_ + 1, tw_, r_, num_, box_cur_);
  if (x1_ == W_)  // past the grid's last column the sums repeat it, as past its last row
    for (int q = 0; q <= C_; ++q)
      std::memcpy(box_cur_[q] + (tw_ - 1) * slot_, box_cur_[q] + (tw_ - 2) * slot_, slot_ * sizeof(float));
  if (yo > y0_) {  // full row 2 yo - 1 lies halfway between grid rows yo - 1 and yo
    for (int q = 0; q <= C_; ++q) simd::midpoint_neon(box_prev_[q], box_cur_[q], tw_ * num_, box_mid_[q]);
    emit(2 * yo - 1, box_mid_);
  }
  if (yo < y1_) emit(2 * yo, box_cur_);
}

void GuidedAggregation::TileSweep::deliver(int y_full) {
  if (out_x1_ > out_x0_)
    pass_.sink->consume(y_full, out_x0_, out_x1_ - out_x0_, w_.output.data() + (out_x0_ - s_ * x0_) * slot_);
}

// Subsampled: full row y_full from grid sums, if it lies in the region.
void GuidedAggregation::TileSweep::emit(int y_full, const float* const* grid_sums) {
  const Rect& region = pass_.region;
  if (y_full < region.y0 || y_full >= region.y1) return;
  const float* gains = pass_.guide->gains_row(y_full) + full_x0_ * C_;
  if (C_ == 1)
    simd::upsample_output_neon<1>(grid_sums, full_n_, num_, gains, w_.output.data());
  else
    simd::upsample_output_neon<3>(grid_sums, full_n_, num_, gains, w_.output.data());
  deliver(y_full);
}

void GuidedAggregation::run_tile(const Pass& pass, int y0, int y1, int x0, int x1, Worker& w) {
  TileSweep(*this, pass, y0, y1, x0, x1, w).run();
}

}  // namespace sh

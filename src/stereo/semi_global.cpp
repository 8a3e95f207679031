#include "stereo/semi_global.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>

#include "core/buffer_list.hpp"
#include "core/error.hpp"
#include "simd/semi_global.hpp"

namespace sh {
namespace {

// A census cost is at most its 64 bits, and the constrained stereo's pulls add at most
// half of that at their default truncation; anything above is clamped. Four path values
// must fit 16 bits.
constexpr int kMaxPixelCost = 128;
constexpr int kMaxPathValue = 16383;

}  // namespace

void SemiGlobalConfig::validate() const {
  auto fail = [](const std::string& m) { throw Error("semi-global aggregation: " + m); };
  if (width <= 0 || height <= 0) fail("image size must be positive");
  if (num_disparities < 1 || num_disparities > 256)
    fail("num-disp must be in [1, 256], got " + std::to_string(num_disparities));
  if (box_radius < 0 || box_radius > 4) fail("box radius must be in [0, 4], got " + std::to_string(box_radius));
  if (threads < 1 || threads > 64) fail("threads must be in [1, 64], got " + std::to_string(threads));
  if (p1 < 0) fail("p1 must be >= 0, got " + std::to_string(p1));
  if (p2 < p1) fail("p2 must be >= p1 (" + std::to_string(p1) + "), got " + std::to_string(p2));
  if (edge_step < 0 || edge_step > 255) fail("edge step must be in [0, 255], got " + std::to_string(edge_step));
  if (edge_step > 0 && (p2_edge < p1 || p2_edge > p2))
    fail("p2_edge (P2 at a colour edge) must lie in [p1, p2] = [" + std::to_string(p1) + ", " + std::to_string(p2) +
         "], got " + std::to_string(p2_edge) + " (edge_step 0 leaves the edges out)");
  if (p2 > kMaxPathValue || box_area() * (kMaxPixelCost + p2) > kMaxPathValue)
    fail("p2 " + std::to_string(p2) + " with box radius " + std::to_string(box_radius) +
         " overflows the 16-bit path sums (box area x (128 + p2) must stay <= " + std::to_string(kMaxPathValue) + ")");
}

struct SemiGlobalAggregation::Worker {
  std::vector<std::uint16_t> read, ring;                       // cost rows as read, and summed along them
  std::vector<std::uint16_t> previous, current;                // path values of the last and this pixel (or row)
  std::vector<std::uint16_t> previous_lowest, current_lowest;  // their minima, per column
  std::vector<float> output;

  std::size_t bytes() const {
    return heap_bytes(read) + heap_bytes(ring) + heap_bytes(previous) + heap_bytes(current) +
           heap_bytes(previous_lowest) + heap_bytes(current_lowest) + heap_bytes(output);
  }
};

SemiGlobalAggregation::SemiGlobalAggregation(const SemiGlobalConfig& config) : config_(config) {
  config.validate();
  p1_ = static_cast<std::uint16_t>(config.p1 * config.box_area());
  p2_ = static_cast<std::uint16_t>(config.p2 * config.box_area());
  p2_edge_ = static_cast<std::uint16_t>(config.p2_edge * config.box_area());
  edges_ = ImageU8(config.width, config.height, 1);
  const std::size_t w = static_cast<std::size_t>(config.width), h = static_cast<std::size_t>(config.height);
  const std::size_t num = static_cast<std::size_t>(config.num_disparities);
  const std::size_t side = 2 * static_cast<std::size_t>(config.box_radius) + 1;
  cost_.resize(w * h * num);
  sums_.resize(w * h * num);
  zeros_.assign(num, 0);
  for (int t = 0; t < config.threads; ++t) {
    auto worker = std::make_unique<Worker>();
    worker->read.resize(w * num);
    worker->ring.resize(side * w * num);
    worker->previous.resize(w * num);
    worker->current.resize(w * num);
    worker->previous_lowest.resize(w);
    worker->current_lowest.resize(w);
    worker->output.resize(w * num);
    workers_.push_back(std::move(worker));
  }
}

SemiGlobalAggregation::~SemiGlobalAggregation() = default;

void SemiGlobalAggregation::account(BufferList& buffers) const {
  buffers.add("region costs", cost_);
  buffers.add("path sums", sums_);
  buffers.add("edges", edges_);
  std::size_t rows = 0;
  for (const auto& w : workers_) rows += w->bytes();
  buffers.add("workers' path rows", rows);
}

void SemiGlobalAggregation::find_edges(int y0, int y1) {
  const ImageU8& g = *guide_;
  const int c = g.channels;
  auto step = [&](const std::uint8_t* p, const std::uint8_t* q) {
    int largest = 0;
    for (int i = 0; i < c; ++i) largest = std::max(largest, std::abs(int{p[i]} - int{q[i]}));
    return largest > config_.edge_step;
  };
  for (int y = region_.y0 + y0; y < region_.y0 + y1; ++y) {
    const std::uint8_t* row = g.row(y);
    const std::uint8_t* above = g.row(std::max(0, y - 1));
    std::uint8_t* out = edges_.row(y);
    for (int x = region_.x0; x < region_.x1; ++x) {
      const std::uint8_t* p = row + x * c;
      out[x] = static_cast<std::uint8_t>((x > 0 && step(p, p - c) ? 1 : 0) | (y > 0 && step(p, above + x * c) ? 2 : 0));
    }
  }
}

// The edge between two neighbours is held by the right or lower one of them.
std::uint16_t SemiGlobalAggregation::p2_into(int x, int y, int dx, int dy) const {
  const bool edge = dy == 0 ? edges_.at(dx > 0 ? x : x + 1, y) & 1 : edges_.at(x, dy > 0 ? y : y + 1) & 2;
  return edge ? p2_edge_ : p2_;
}

// Box sums with the image's border replicated: each row summed along, then a ring of
// the last 2 box_radius + 1 such rows summed down. Then the paths left to right and back.
void SemiGlobalAggregation::rows(const CostSource& costs, const Rect& region, int y0, int y1, Worker& w) {
  const int b = config_.box_radius, side = 2 * b + 1, W = costs.width(), H = costs.height();
  const int cx0 = std::max(0, region.x0 - b), cx1 = std::min(W, region.x1 + b);
  const std::size_t num = static_cast<std::size_t>(num_), row_size = static_cast<std::size_t>(width_) * num;
  auto summed_row = [&](int v) {  // region row v (may lie outside the image)
    costs.row(std::clamp(region.y0 + v, 0, H - 1), cx0, 1, cx1 - cx0, w.read.data());
    std::uint16_t* out = w.ring.data() + static_cast<std::size_t>((v + b) % side) * row_size;
    for (int dx = -b; dx <= b; ++dx) {
      // The first offset writes every column of the row; the others add to it.
      const auto term = dx == -b ? simd::copy_capped_neon : simd::add_capped_neon;
      // Columns whose neighbour lies in the image take one run; the rest its border column.
      const int inside0 = std::clamp(-dx, region.x0, region.x1), inside1 = std::clamp(W - dx, inside0, region.x1);
      auto column = [&](int x) { return w.read.data() + static_cast<std::size_t>(x - cx0) * num; };
      auto target = [&](int x) { return out + static_cast<std::size_t>(x - region.x0) * num; };
      for (int x = region.x0; x < inside0; ++x) term(column(0), num, kMaxPixelCost, target(x));
      if (inside1 > inside0)  // a region narrower than the box at the border may have none
        term(column(inside0 + dx), static_cast<std::size_t>(inside1 - inside0) * num, kMaxPixelCost, target(inside0));
      for (int x = inside1; x < region.x1; ++x) term(column(W - 1), num, kMaxPixelCost, target(x));
    }
  };
  if (guide_) find_edges(y0, y1);
  for (int v = y0 - b; v < y0 + b; ++v) summed_row(v);
  for (int y = y0; y < y1; ++y) {
    summed_row(y + b);
    std::uint16_t* cost = cost_.data() + static_cast<std::size_t>(y) * row_size;
    std::copy_n(w.ring.data(), row_size, cost);
    for (int s = 1; s < side; ++s)
      simd::add_capped_neon(w.ring.data() + static_cast<std::size_t>(s) * row_size, row_size, 0xffff, cost);
    std::uint16_t* sums = sums_.data() + static_cast<std::size_t>(y) * row_size;
    for (const int dx : {+1, -1}) {
      std::uint16_t* prev = w.previous.data();
      std::uint16_t* cur = w.current.data();
      std::uint16_t lowest = 0;
      for (int i = 0; i < width_; ++i) {
        const int x = dx > 0 ? i : width_ - 1 - i;
        const std::size_t at = static_cast<std::size_t>(x) * num;
        const std::uint16_t* sums_in = dx > 0 ? zeros_.data() : sums + at;  // the first path writes the sums
        lowest = i == 0 ? simd::sgm_start_neon(cost + at, num_, cur, sums_in, sums + at)
                        : simd::sgm_step_neon(cost + at, prev, num_, lowest, p1_,
                                              guide_ ? p2_into(region_.x0 + x, region_.y0 + y, dx, 0) : p2_, cur,
                                              sums_in, sums + at);
        std::swap(prev, cur);
      }
    }
  }
}

void SemiGlobalAggregation::columns(int x0, int x1, Worker& w) {
  const std::size_t num = static_cast<std::size_t>(num_), row_size = static_cast<std::size_t>(width_) * num;
  for (const int dy : {+1, -1}) {
    for (int i = 0; i < height_; ++i) {
      const std::size_t row = static_cast<std::size_t>(dy > 0 ? i : height_ - 1 - i) * row_size;
      for (int x = x0; x < x1; ++x) {
        const std::size_t at = static_cast<std::size_t>(x) * num, band = static_cast<std::size_t>(x - x0) * num;
        const std::uint16_t* cost = cost_.data() + row + at;
        std::uint16_t* sums = sums_.data() + row + at;
        w.current_lowest[x - x0] =
            i == 0 ? simd::sgm_start_neon(cost, num_, w.current.data() + band, sums, sums)
                   : simd::sgm_step_neon(
                         cost, w.previous.data() + band, num_, w.previous_lowest[x - x0], p1_,
                         guide_ ? p2_into(region_.x0 + x, region_.y0 + (dy > 0 ? i : height_ - 1 - i), 0, dy) : p2_,
                         w.current.data() + band, sums, sums);
      }
      std::swap(w.previous, w.current);
      std::swap(w.previous_lowest, w.current_lowest);
    }
  }
}

void SemiGlobalAggregation::run(const CostSource& costs, AggregatedRowSink& sink, const Rect& region, ThreadPool& pool,
                                const ImageU8* guide) {
  check_region(region, config_.width, config_.height, "semi-global aggregation");
  if (costs.width() != config_.width || costs.height() != config_.height ||
      costs.num_disparities() > config_.num_disparities)
    throw Error("semi-global aggregation: the cost volume (" + std::to_string(costs.width()) + "x" +
                std::to_string(costs.height()) + ", " + std::to_string(costs.num_disparities()) +
                " disparities) does not fit the one configured");
  if (pool.size() > static_cast<int>(workers_.size()))
    throw Error("semi-global aggregation: a pool of " + std::to_string(pool.size()) + " threads, configured for " +
                std::to_string(workers_.size()));
  if (guide && (guide->width != config_.width || guide->height != config_.height))
    throw Error("semi-global aggregation: a " + std::to_string(guide->width) + "x" + std::to_string(guide->height) +
                " guide for " + std::to_string(config_.width) + "x" + std::to_string(config_.height) + " costs");
  guide_ = config_.edge_step > 0 ? guide : nullptr;
  region_ = region;
  width_ = region.width();
  height_ = region.height();
  num_ = costs.num_disparities();
  const int bands = pool.size();
  auto row_bands = [&](int t, int worker) {
    rows(costs, region, height_ * t / bands, height_ * (t + 1) / bands, *workers_[worker]);
  };
  pool.run(bands, row_bands);
  auto column_bands = [&](int t, int worker) {
    columns(width_ * t / bands, width_ * (t + 1) / bands, *workers_[worker]);
  };
  pool.run(bands, column_bands);
  const std::size_t row_size = static_cast<std::size_t>(width_) * num_;
  auto output = [&](int t, int worker) {
    float* out = workers_[worker]->output.data();
    for (int y = height_ * t / bands; y < height_ * (t + 1) / bands; ++y) {
      simd::widen_to_float_neon(sums_.data() + static_cast<std::size_t>(y) * row_size, row_size, out);
      sink.consume(region.y0 + y, region.x0, width_, out);
    }
  };
  pool.run(bands, output);
}

}  // namespace sh

#include "stereo/semi_global.hpp"

#include <algorithm>
#include <string>

#include "core/error.hpp"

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
  if (p1 < 0) fail("p1 must be >= 0, got " + std::to_string(p1));
  if (p2 < p1) fail("p2 must be >= p1 (" + std::to_string(p1) + "), got " + std::to_string(p2));
  if (p2 > kMaxPathValue || box_area() * (kMaxPixelCost + p2) > kMaxPathValue)
    fail("p2 " + std::to_string(p2) + " with box radius " + std::to_string(box_radius) +
         " overflows the 16-bit path sums (box area x (128 + p2) must stay <= " + std::to_string(kMaxPathValue) +
         ")");
}

SemiGlobalAggregation::SemiGlobalAggregation(const SemiGlobalConfig& config) : config_(config) {
  config.validate();
  p1_ = config.p1 * config.box_area();
  p2_ = config.p2 * config.box_area();
  const std::size_t w = static_cast<std::size_t>(config.width), h = static_cast<std::size_t>(config.height);
  const std::size_t num = static_cast<std::size_t>(config.num_disparities);
  const std::size_t side = 2 * static_cast<std::size_t>(config.box_radius) + 1;
  cost_.resize(w * h * num);
  sums_.resize(w * h * num);
  read_.resize(w * num);
  horizontal_.resize(side * w * num);
  previous_.resize(w * num);
  current_.resize(w * num);
  output_.resize(w * num);
}

// Box sums with the image's border replicated: rows summed along, then a ring of the
// last 2 box_radius + 1 such rows summed down.
void SemiGlobalAggregation::box_costs(const CostSource& costs, const Rect& region) {
  const int b = config_.box_radius, side = 2 * b + 1, W = costs.width(), H = costs.height();
  const int cx0 = std::max(0, region.x0 - b), cx1 = std::min(W, region.x1 + b);
  const std::size_t row_size = static_cast<std::size_t>(width_) * num_;
  auto summed_row = [&](int v) {  // virtual row v (may lie outside the image)
    const int y = std::clamp(v, 0, H - 1);
    costs.row(y, cx0, 1, cx1 - cx0, read_.data());
    std::uint16_t* out = horizontal_.data() + static_cast<std::size_t>((v - (region.y0 - b)) % side) * row_size;
    for (int x = region.x0; x < region.x1; ++x) {
      std::uint16_t* o = out + static_cast<std::size_t>(x - region.x0) * num_;
      std::fill_n(o, num_, std::uint16_t{0});
      for (int dx = -b; dx <= b; ++dx) {
        const std::uint16_t* c = read_.data() + static_cast<std::size_t>(std::clamp(x + dx, 0, W - 1) - cx0) * num_;
        for (int k = 0; k < num_; ++k)
          o[k] = static_cast<std::uint16_t>(o[k] + std::min<int>(c[k], kMaxPixelCost));
      }
    }
  };
  for (int v = region.y0 - b; v < region.y0 + b; ++v) summed_row(v);
  for (int y = region.y0; y < region.y1; ++y) {
    summed_row(y + b);
    std::uint16_t* out = cost_.data() + static_cast<std::size_t>(y - region.y0) * row_size;
    std::fill_n(out, row_size, std::uint16_t{0});
    for (int s = 0; s < side; ++s) {
      const std::uint16_t* in = horizontal_.data() + static_cast<std::size_t>(s) * row_size;
      for (std::size_t i = 0; i < row_size; ++i) out[i] = static_cast<std::uint16_t>(out[i] + in[i]);
    }
  }
}

namespace {

// One step of a path: from the previous pixel's values `prev` to this pixel's `out`.
void path_step(const std::uint16_t* cost, const std::uint16_t* prev, int num, int p1, int p2, std::uint16_t* out) {
  const int lowest = *std::min_element(prev, prev + num);
  for (int k = 0; k < num; ++k) {
    int best = std::min<int>(prev[k], lowest + p2);
    if (k > 0) best = std::min(best, prev[k - 1] + p1);
    if (k + 1 < num) best = std::min(best, prev[k + 1] + p1);
    out[k] = static_cast<std::uint16_t>(cost[k] + best - lowest);
  }
}

void add_into(const std::uint16_t* values, int num, std::uint16_t* sums) {
  for (int k = 0; k < num; ++k) sums[k] = static_cast<std::uint16_t>(sums[k] + values[k]);
}

}  // namespace

void SemiGlobalAggregation::add_row_path(int y, int dx) {
  const std::size_t row = static_cast<std::size_t>(y) * width_;
  std::uint16_t* prev = previous_.data();
  std::uint16_t* cur = current_.data();
  for (int i = 0; i < width_; ++i) {
    const int x = dx > 0 ? i : width_ - 1 - i;
    const std::uint16_t* cost = cost_.data() + (row + x) * num_;
    if (i == 0)
      std::copy_n(cost, num_, cur);
    else
      path_step(cost, prev, num_, p1_, p2_, cur);
    add_into(cur, num_, sums_.data() + (row + x) * num_);
    std::swap(prev, cur);
  }
}

void SemiGlobalAggregation::add_column_paths(int dy) {
  const std::size_t row_size = static_cast<std::size_t>(width_) * num_;
  for (int i = 0; i < height_; ++i) {
    const int y = dy > 0 ? i : height_ - 1 - i;
    const std::uint16_t* cost = cost_.data() + static_cast<std::size_t>(y) * row_size;
    if (i == 0) {
      std::copy_n(cost, row_size, current_.data());
    } else {
      for (int x = 0; x < width_; ++x)
        path_step(cost + static_cast<std::size_t>(x) * num_, previous_.data() + static_cast<std::size_t>(x) * num_,
                  num_, p1_, p2_, current_.data() + static_cast<std::size_t>(x) * num_);
    }
    add_into(current_.data(), static_cast<int>(row_size), sums_.data() + static_cast<std::size_t>(y) * row_size);
    std::swap(previous_, current_);
  }
}

void SemiGlobalAggregation::run(const CostSource& costs, AggregatedRowSink& sink, const Rect& region) {
  check_region(region, config_.width, config_.height, "semi-global aggregation");
  if (costs.width() != config_.width || costs.height() != config_.height ||
      costs.num_disparities() > config_.num_disparities)
    throw Error("semi-global aggregation: the cost volume (" + std::to_string(costs.width()) + "x" +
                std::to_string(costs.height()) + ", " + std::to_string(costs.num_disparities()) +
                " disparities) does not fit the one configured");
  width_ = region.width(), height_ = region.height(), num_ = costs.num_disparities();
  box_costs(costs, region);
  const std::size_t volume = static_cast<std::size_t>(width_) * height_ * num_;
  std::fill_n(sums_.begin(), volume, std::uint16_t{0});
  for (int y = 0; y < height_; ++y) {
    add_row_path(y, +1);
    add_row_path(y, -1);
  }
  add_column_paths(+1);
  add_column_paths(-1);
  const std::size_t row_size = static_cast<std::size_t>(width_) * num_;
  for (int y = 0; y < height_; ++y) {
    const std::uint16_t* s = sums_.data() + static_cast<std::size_t>(y) * row_size;
    std::copy_n(s, row_size, output_.begin());
    sink.consume(region.y0 + y, region.x0, width_, output_.data());
  }
}

}  // namespace sh

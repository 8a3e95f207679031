#include "stereo/census_cost.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <string>

#include "core/buffer_list.hpp"
#include "core/error.hpp"
#include "simd/census.hpp"
#include "simd/hamming_cost.hpp"

namespace sh {

CensusCost::CensusCost(int width, int height, CensusWindow window, int min_disparity, int num_disparities,
                       int max_disparity, int row_step)
    : width_(width),
      height_(height),
      window_(window),
      min_disparity_(min_disparity),
      num_(num_disparities),
      capacity_(num_disparities),
      max_disparity_(std::max(max_disparity, min_disparity + num_disparities)),
      row_step_(row_step),
      wide_(window.bits() > 32),
      pad_x_(window.width / 2),
      pad_y_(window.height / 2),
      padded_(width + 2 * (window.width / 2), height + 2 * (window.height / 2), 1),
      right_front_(std::max(0, -min_disparity)),
      right_stride_(right_front_ + width + std::max(0, max_disparity_ - 1)) {
  if (window.width % 2 == 0 || window.height % 2 == 0 || window.width < 3 || window.height < 3)
    throw Error("census window must have odd sides of at least 3");
  if (window.bits() > 64) throw Error("census window has more than 64 neighbours");
  if (row_step < 1) throw Error("census row step must be at least 1");
  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  const std::size_t right = static_cast<std::size_t>(right_stride_) * height;
  if (wide_) {
    left64_.assign(pixels, 0);
    right64_.assign(right, 0);
  } else {
    left32_.assign(pixels, 0);
    right32_.assign(right, 0);
  }
}

void CensusCost::transform(const ImageU8& grey, bool reversed, ThreadPool& pool) {
  // Replicate the border so the window never leaves the image.
  const int pw = padded_.width;
  for (int y = 0; y < padded_.height; ++y) {
    const uint8_t* src = grey.row(std::clamp(y - pad_y_, 0, height_ - 1));
    uint8_t* dst = padded_.row(y);
    std::memset(dst, src[0], pad_x_);
    std::memcpy(dst + pad_x_, src, width_);
    std::memset(dst + pad_x_ + width_, src[width_ - 1], pw - pad_x_ - width_);
  }
  const int rows = (height_ + row_step_ - 1) / row_step_;
  auto band = [&](int b, int) {
    for (int r = rows * b / pool.size(); r < rows * (b + 1) / pool.size(); ++r) {
      const int y = r * row_step_;
      const uint8_t* src = padded_.row(y + pad_y_) + pad_x_;
      const std::size_t at =
          reversed ? static_cast<std::size_t>(y) * right_stride_ + right_front_ : static_cast<std::size_t>(y) * width_;
      if (wide_) {
        uint64_t* out = (reversed ? right64_.data() : left64_.data()) + at;
        simd::census_row_u64_neon(src, pw, width_, window_.width, window_.height, out);
        if (reversed) std::reverse(out, out + width_);
      } else {
        uint32_t* out = (reversed ? right32_.data() : left32_.data()) + at;
        simd::census_row_u32_neon(src, pw, width_, window_.width, window_.height, out);
        if (reversed) std::reverse(out, out + width_);
      }
    }
  };
  pool.run(pool.size(), band);
}

void CensusCost::compute(const ImageU8& left_grey, const ImageU8& right_grey, ThreadPool& pool) {
  for (const ImageU8* g : {&left_grey, &right_grey})
    if (g->width != width_ || g->height != height_ || g->channels != 1)
      throw Error("census: expected a " + std::to_string(width_) + "x" + std::to_string(height_) + " grey image, got " +
                  std::to_string(g->width) + "x" + std::to_string(g->height) + "x" + std::to_string(g->channels));
  transform(left_grey, false, pool);
  transform(right_grey, true, pool);
}

void CensusCost::account(BufferList& buffers) const {
  buffers.add("padded grey", padded_);
  buffers.add("transforms", heap_bytes(left32_) + heap_bytes(right32_) + heap_bytes(left64_) + heap_bytes(right64_));
}

void CensusCost::set_window(int d, int num) {
  // Only on failure: the live path calls this every frame.
  auto window = [&] { return "census: disparity window [" + std::to_string(d) + ", " + std::to_string(d + num) + ")"; };
  if (num < 16 || num > capacity_ || num % 16 != 0)
    throw Error(window() + " is not a multiple of 16 wide in [16, " + std::to_string(capacity_) + "]");
  if (d < -right_front_ || d + num > max_disparity_)
    throw Error(window() + " leaves the padded range [" + std::to_string(-right_front_) + ", " +
                std::to_string(max_disparity_) + ")");
  min_disparity_ = d;
  num_ = num;
}

void CensusCost::row(int y, int x0, int step, int n, std::uint16_t* out) const {
  const std::size_t left_at = static_cast<std::size_t>(y) * width_;
  const std::size_t right_at = static_cast<std::size_t>(y) * right_stride_ + right_front_;
  if (wide_)
    simd::hamming_cost_row_u64(left64_.data() + left_at, right64_.data() + right_at, width_, x0, step, n,
                               min_disparity_, num_, invalid_cost(), out);
  else
    simd::hamming_cost_row_u32(left32_.data() + left_at, right32_.data() + right_at, width_, x0, step, n,
                               min_disparity_, num_, invalid_cost(), out);
}

std::uint16_t CensusCost::cost(int x, int y, int d) const {
  const int right_x = x - d;
  if (right_x < 0 || right_x >= width_) return invalid_cost();
  const std::size_t left_at = static_cast<std::size_t>(y) * width_ + x;
  const std::size_t right_at = static_cast<std::size_t>(y) * right_stride_ + right_front_ + (width_ - 1 - right_x);
  return static_cast<std::uint16_t>(wide_ ? std::popcount(left64_[left_at] ^ right64_[right_at])
                                          : std::popcount(left32_[left_at] ^ right32_[right_at]));
}

}  // namespace sh

#pragma once
#include <cstdint>
#include <vector>

#include "core/thread_pool.hpp"
#include "image/image.hpp"
#include "stereo/cost_source.hpp"

namespace sh {

class BufferList;

struct CensusWindow {
  int width = 9;
  int height = 7;
  int bits() const { return width * height - 1; }
};

// Census transform of a rectified grey pair and its Hamming matching cost
// (Zabih & Woodfill 1994). Words are 32 bits for windows of up to 32 neighbours, else 64.
// Only every row_step-th row is transformed, and row() serves only those rows: the
// subsampled guided filter asks for no others.
class CensusCost final : public CostSource {
 public:
  // The right buffers are padded for windows up to max_disparity (at least the first).
  CensusCost(int width, int height, CensusWindow window, int min_disparity, int num_disparities, int max_disparity,
             int row_step);

  // Rows are spread over the pool's workers.
  void compute(const ImageU8& left_grey, const ImageU8& right_grey, ThreadPool& pool);

  int width() const override { return width_; }
  int height() const override { return height_; }
  int min_disparity() const override { return min_disparity_; }
  int num_disparities() const override { return num_; }
  // Cost where the match leaves the image: what a random match costs, so that a window
  // reaching past the border neither attracts nor repels a disparity.
  std::uint16_t invalid_cost() const { return static_cast<std::uint16_t>(window_.bits() / 2); }
  void row(int y, int x0, int step, int n, std::uint16_t* out) const override;
  // One pixel's cost at any disparity, the window's or not; y a transformed row.
  std::uint16_t cost(int x, int y, int d) const;
  int row_step() const { return row_step_; }
  // Searches [d, d + num) from now on: num a multiple of 16, at most the constructor's
  // num_disparities, and the window within [min(0, initial min_disparity), max_disparity).
  void set_window(int d, int num);
  void account(BufferList& buffers) const;

 private:
  void transform(const ImageU8& grey, bool reversed, ThreadPool& pool);

  int width_, height_;
  CensusWindow window_;
  int min_disparity_, num_, capacity_, max_disparity_, row_step_;
  bool wide_;
  int pad_x_, pad_y_;
  ImageU8 padded_;
  int right_front_;   // right_rev row slot of index 0
  int right_stride_;  // words per reversed right row
  std::vector<std::uint32_t> left32_, right32_;
  std::vector<std::uint64_t> left64_, right64_;
};

}  // namespace sh

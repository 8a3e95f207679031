#pragma once
#include <cstdint>
#include <vector>

#include "image/image.hpp"

namespace sh {

class BufferList;

// Per-pixel statistics of a guided-filter guide (He et al. 2013) for box radius r, with
// the border replicated: the padded guide rows the aggregation reads, the per-pixel
// constants of simd/guided_kernels.hpp, and the output gains N I_c. eps is in units of
// intensity in [0, 1] squared, as in He et al. With subsample 2 (He & Sun's fast guided
// filter) rows, constants and the radius belong to the grid of every second pixel and
// row; the gains stay at full resolution.
class GuideStatistics {
 public:
  GuideStatistics(int width, int height, int channels, int radius, float eps, int subsample);

  void compute(const ImageU8& guide);
  void account(BufferList& buffers) const;

  int width() const { return width_; }
  int height() const { return height_; }
  int subsample() const { return subsample_; }
  int grid_width() const { return grid_width_; }
  int grid_height() const { return grid_height_; }
  int channels() const { return channels_; }
  int radius() const { return radius_; }
  // Grid guide values padded by 2r columns (2r + 1 on the right): row(y) points at column -2r.
  const std::uint8_t* padded_row(int y) const { return padded_.row(y); }
  // Grid constants padded by r columns (r + 1 on the right): row(y) points at column -r.
  const float* constants_row(int y) const { return constants_.row(y); }
  // Full-resolution gains.
  const float* gains_row(int y) const { return gains_.row(y); }

 private:
  void box(const std::vector<double>& src, std::vector<double>& dst);

  int width_, height_, channels_, radius_, subsample_, grid_width_, grid_height_;
  double eps_;
  ImageU8 grid_;
  ImageU8 padded_;
  ImageF32 constants_;
  ImageF32 gains_;
  std::vector<std::vector<double>> products_, means_;
  std::vector<double> scratch_;
};

}  // namespace sh

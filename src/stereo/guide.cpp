#include "stereo/guide.hpp"

#include <algorithm>
#include <cstring>

#include "core/buffer_list.hpp"
#include "core/error.hpp"
#include "simd/guided_kernels.hpp"

namespace sh {

GuideStatistics::GuideStatistics(int width, int height, int channels, int radius, float eps, int subsample)
    : width_(width),
      height_(height),
      channels_(channels),
      radius_(radius),
      subsample_(subsample),
      grid_width_((width + subsample - 1) / subsample),
      grid_height_((height + subsample - 1) / subsample),
      eps_(static_cast<double>(eps) * 255.0 * 255.0),
      grid_(subsample > 1 ? grid_width_ : 0, subsample > 1 ? grid_height_ : 0, channels),
      // One more column on the right: the subsampled filter also reads the column after
      // the grid's last (see GuidedAggregation::run_tile).
      padded_(grid_width_ + 4 * radius + 1, grid_height_, channels),
      constants_(grid_width_ + 2 * radius + 1, grid_height_, simd::guide_constant_stride(channels)),
      gains_(width, height, channels) {
  if (channels != 1 && channels != 3) throw Error("guide must have 1 or 3 channels");
  if (subsample != 1 && subsample != 2) throw Error("guide subsample must be 1 or 2");
  const int planes = channels == 1 ? 2 : 9;  // I, I^2  or  I_c, I_c I_e
  const std::size_t n = static_cast<std::size_t>(grid_width_) * grid_height_;
  products_.assign(planes, std::vector<double>(n));
  means_.assign(planes, std::vector<double>(n));
  scratch_.assign(n, 0.0);
}

// Box mean of radius r with replicated borders, separable, O(1) per pixel.
void GuideStatistics::box(const std::vector<double>& src, std::vector<double>& dst) {
  const int r = radius_, w = grid_width_, h = grid_height_;
  const double inv = 1.0 / ((2.0 * r + 1) * (2.0 * r + 1));
  for (int x = 0; x < w; ++x) {
    double s = 0;
    for (int t = -r; t <= r; ++t) s += src[std::clamp(t, 0, h - 1) * w + x];
    for (int y = 0; y < h; ++y) {
      scratch_[y * w + x] = s;
      s += src[std::min(y + r + 1, h - 1) * w + x] - src[std::max(y - r, 0) * w + x];
    }
  }
  for (int y = 0; y < h; ++y) {
    const double* row = &scratch_[y * w];
    double s = 0;
    for (int t = -r; t <= r; ++t) s += row[std::clamp(t, 0, w - 1)];
    for (int x = 0; x < w; ++x) {
      dst[y * w + x] = s * inv;
      s += row[std::min(x + r + 1, w - 1)] - row[std::max(x - r, 0)];
    }
  }
}

void GuideStatistics::compute(const ImageU8& guide) {
  if (guide.width != width_ || guide.height != height_ || guide.channels != channels_)
    throw Error("guide: expected " + std::to_string(width_) + "x" + std::to_string(height_) + "x" +
                std::to_string(channels_) + ", got " + std::to_string(guide.width) + "x" +
                std::to_string(guide.height) + "x" + std::to_string(guide.channels));
  const int C = channels_, w = grid_width_, h = grid_height_, r = radius_, s = subsample_;
  const double N = (2.0 * r + 1) * (2.0 * r + 1);
  const std::size_t n = static_cast<std::size_t>(w) * h;

  for (int y = 0; y < height_; ++y) {
    const uint8_t* src = guide.row(y);
    float* g = gains_.row(y);
    for (int i = 0; i < width_ * C; ++i) g[i] = static_cast<float>(N * src[i]);
  }
  // The grid takes every s-th pixel of every s-th row.
  const ImageU8* grid = &guide;
  if (s > 1) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) std::memcpy(&grid_.at(x, y), &guide.at(s * x, s * y), C);
    grid = &grid_;
  }
  for (int y = 0; y < h; ++y) {
    const uint8_t* src = grid->row(y);
    uint8_t* dst = padded_.row(y);
    for (int x = -2 * r; x < w + 2 * r + 1; ++x)
      std::memcpy(dst + (x + 2 * r) * C, src + std::clamp(x, 0, w - 1) * C, C);
  }

  // Products: grey I, I^2; RGB I_0..I_2 then I_0I_0 I_0I_1 I_0I_2 I_1I_1 I_1I_2 I_2I_2.
  for (std::size_t i = 0; i < n; ++i) {
    const uint8_t* p = &grid->pixels[i * C];
    if (C == 1) {
      products_[0][i] = p[0];
      products_[1][i] = double(p[0]) * p[0];
    } else {
      int at = 3;
      for (int c = 0; c < 3; ++c) {
        products_[c][i] = p[c];
        for (int e = c; e < 3; ++e) products_[at++][i] = double(p[c]) * p[e];
      }
    }
  }
  for (std::size_t k = 0; k < products_.size(); ++k) box(products_[k], means_[k]);

  const int stride = simd::guide_constant_stride(C);
  for (int y = 0; y < h; ++y) {
    float* row = constants_.row(y);
    for (int x = -r; x < w + r + 1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + std::clamp(x, 0, w - 1);
      float* k = row + (x + r) * stride;
      if (C == 1) {
        const double m = means_[0][i];
        const double var = std::max(0.0, means_[1][i] - m * m);
        k[0] = static_cast<float>(m);
        k[1] = static_cast<float>(1.0 / (N * (var + eps_)));
        k[2] = static_cast<float>(N * m);
      } else {
        const double m[3] = {means_[0][i], means_[1][i], means_[2][i]};
        auto cov = [&](int plane, int c, int e) { return means_[plane][i] - m[c] * m[e]; };
        const double a = cov(3, 0, 0) + eps_, b = cov(4, 0, 1), c = cov(5, 0, 2);
        const double d = cov(6, 1, 1) + eps_, e = cov(7, 1, 2), f = cov(8, 2, 2) + eps_;
        // Inverse of the symmetric [[a b c] [b d e] [c e f]] by cofactors.
        const double A = d * f - e * e, B = c * e - b * f, Cc = b * e - c * d;
        const double D = a * f - c * c, E = b * c - a * e, F = a * d - b * b;
        const double scale = 1.0 / ((a * A + b * B + c * Cc) * N);
        const double inv[6] = {A * scale, B * scale, Cc * scale, D * scale, E * scale, F * scale};
        for (int q = 0; q < 3; ++q) k[q] = static_cast<float>(m[q]);
        for (int q = 0; q < 6; ++q) k[3 + q] = static_cast<float>(inv[q]);
        for (int q = 0; q < 3; ++q) k[9 + q] = static_cast<float>(N * m[q]);
      }
    }
  }
}

void GuideStatistics::account(BufferList& buffers) const {
  buffers.add("grid and padded guide", heap_bytes(grid_) + heap_bytes(padded_));
  buffers.add("coefficients", heap_bytes(constants_) + heap_bytes(gains_));
  buffers.add("products and means", heap_bytes(products_) + heap_bytes(means_) + heap_bytes(scratch_));
}

}  // namespace sh

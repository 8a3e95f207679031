#include "eval/texture.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.hpp"

namespace sh {
namespace {

constexpr int kRadius = 5;  // 11x11 windows

ImageF32 high_pass(const ImageU8& rgb) {
  const int w = rgb.width, h = rgb.height;
  ImageF32 grey(w, h), rows(w, h), out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      grey.at(x, y) = (static_cast<float>(rgb.at(x, y, 0)) + rgb.at(x, y, 1) + rgb.at(x, y, 2)) / 3.0f;
  constexpr int r = 6;  // 3 sigma
  float kernel[2 * r + 1], sum = 0;
  for (int k = -r; k <= r; ++k) sum += kernel[k + r] = std::exp(-0.125f * static_cast<float>(k * k));
  for (float& k : kernel) k /= sum;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float s = 0;
      for (int k = -r; k <= r; ++k) s += kernel[k + r] * grey.at(std::clamp(x + k, 0, w - 1), y);
      rows.at(x, y) = s;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float s = 0;
      for (int k = -r; k <= r; ++k) s += kernel[k + r] * rows.at(x, std::clamp(y + k, 0, h - 1));
      out.at(x, y) = grey.at(x, y) - s;
    }
  return out;
}

}  // namespace

double shared_texture(const ImageU8& left, const ImageU8& right, const ImageU8& region, const ImageF32& disparity,
                      float search, int step) {
  const int w = left.width, h = left.height;
  const bool sizes = right.width == w && right.height == h && region.width == w && region.height == h &&
                     disparity.width == w && disparity.height == h;
  if (!sizes || left.channels != 3 || right.channels != 3 || region.channels != 1 || disparity.channels != 1)
    throw Error("shared_texture: needs two RGB views, a one-channel region and a disparity, all of one size");
  if (step < 1 || !(search >= 0)) throw Error("shared_texture: step must be >= 1 and search >= 0");
  const ImageF32 l = high_pass(left), r = high_pass(right);
  constexpr int n = (2 * kRadius + 1) * (2 * kRadius + 1);
  std::vector<double> per_pixel;
  float pl[n], pr[n];
  long index = 0;
  for (int y = kRadius; y < h - kRadius; ++y)
    for (int x = 0; x < w; ++x) {
      if (!region.at(x, y) || index++ % step) continue;
      const float d0 = disparity.at(x, y);
      if (!(d0 >= 0) || x - kRadius < 0 || x + kRadius >= w || x - (d0 + search) - kRadius - 1 < 0 ||
          x - (d0 - search) + kRadius + 1 >= w)
        continue;
      float mean_l = 0;
      for (int v = -kRadius, i = 0; v <= kRadius; ++v)
        for (int u = -kRadius; u <= kRadius; ++u) mean_l += pl[i++] = l.at(x + u, y + v);
      mean_l /= n;
      double var_l = 0;
      for (float& p : pl) {
        p -= mean_l;
        var_l += p * p;
      }
      double pixel_best = -1;
      for (float d = d0 - search; d <= d0 + search + 1e-3f; d += 0.25f) {
        const float xr = x - d, fx = std::floor(xr), f = xr - fx;
        const int x0 = static_cast<int>(fx);
        float mean_r = 0;
        for (int v = -kRadius, i = 0; v <= kRadius; ++v)
          for (int u = -kRadius; u <= kRadius; ++u)
            mean_r += pr[i++] = (1 - f) * r.at(x0 + u, y + v) + f * r.at(x0 + u + 1, y + v);
        mean_r /= n;
        double var_r = 0, cov = 0;
        for (int i = 0; i < n; ++i) {
          const double q = pr[i] - mean_r;
          var_r += q * q;
          cov += pl[i] * q;
        }
        pixel_best = std::max(pixel_best, cov / std::sqrt(var_l * var_r + 1e-9));
      }
      per_pixel.push_back(pixel_best);
    }
  if (per_pixel.empty()) return -1;
  std::nth_element(per_pixel.begin(), per_pixel.begin() + per_pixel.size() / 2, per_pixel.end());
  return per_pixel[per_pixel.size() / 2];
}

}  // namespace sh

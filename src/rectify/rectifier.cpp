#include "rectify/rectifier.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "rectify/rectification.hpp"
#include "simd/remap.hpp"

namespace sh {

namespace {

using Matrix3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// Rectified pixel (x, y, 1) to the ray in the raw camera: (P[:, 0:3] R)^-1.
Matrix3 pixel_to_ray(const std::array<double, 9>& R, const std::array<double, 12>& P) {
  Matrix3 projection;
  projection << P[0], P[1], P[2], P[4], P[5], P[6], P[8], P[9], P[10];
  return (projection * Eigen::Map<const Matrix3>(R.data())).inverse();
}

StereoCalibration with_rectification(StereoCalibration calibration) {
  if (!calibration.rectified) stereo_rectify(calibration);
  return calibration;
}

// A source coordinate in 1/32 px; far-away and non-finite ones go well outside.
int32_t fixed_point(double coordinate) {
  constexpr double kFar = 1 << 20;
  if (!(std::abs(coordinate) < kFar)) return static_cast<int32_t>(-kFar * simd::kRemapFractionScale);
  return static_cast<int32_t>(std::lrint(coordinate * simd::kRemapFractionScale));
}

void require_pixels(const ImageU8& image, const char* which) {
  if (image.channels != 1 && image.channels != 3)
    throw Error(std::string(which) + " image: " + std::to_string(image.channels) + " channels, expected 1 or 3");
}

}  // namespace

RemapTable::RemapTable(const CameraIntrinsics& camera, const std::array<double, 9>& R, const std::array<double, 12>& P,
                       int raw_width, int raw_height, int width, int height)
    : raw_width_(raw_width), raw_height_(raw_height), width_(width), height_(height) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  tap_.assign(n, 0);
  frac_x_.assign(n, 0);
  frac_y_.assign(n, 0);
  const Matrix3 to_ray = pixel_to_ray(R, P);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Eigen::Vector3d ray = to_ray * Eigen::Vector3d(x, y, 1.0);
      const PixelPoint raw = distort(camera, ray.x() / ray.z(), ray.y() / ray.z());
      add_pixel(y * width + x, raw.x, raw.y);
    }
}

void RemapTable::add_pixel(int index, double u, double v) {
  const int32_t fu = fixed_point(u), fv = fixed_point(v);
  const int32_t x = fu >> simd::kRemapFractionBits, y = fv >> simd::kRemapFractionBits;
  const auto frac_x = static_cast<uint8_t>(fu & (simd::kRemapFractionScale - 1));
  const auto frac_y = static_cast<uint8_t>(fv & (simd::kRemapFractionScale - 1));
  if (x >= 0 && y >= 0 && x + 1 < raw_width_ && y + 1 < raw_height_) {
    tap_[index] = y * raw_width_ + x;
    frac_x_[index] = frac_x;
    frac_y_[index] = frac_y;
  } else {
    border_.push_back({index, x, y, frac_x, frac_y});  // its table entry stays at the safe tap 0
  }
}

void RemapTable::apply(const ImageU8& raw, ImageU8& out) const {
  if (raw.width != raw_width_ || raw.height != raw_height_)
    throw Error("rectify: a " + std::to_string(raw.width) + "x" + std::to_string(raw.height) + " image for a " +
                std::to_string(raw_width_) + "x" + std::to_string(raw_height_) + " calibration");
  if (out.width != width_ || out.height != height_ || out.channels != raw.channels)
    out = ImageU8(width_, height_, raw.channels);
  const int n = width_ * height_;
  if (raw.channels == 3)
    simd::remap_rgb_neon(raw.pixels.data(), raw_width_, tap_.data(), frac_x_.data(), frac_y_.data(), n,
                         out.pixels.data());
  else
    simd::remap_grey_neon(raw.pixels.data(), raw_width_, tap_.data(), frac_x_.data(), frac_y_.data(), n,
                          out.pixels.data());
  apply_border(raw, out);
}

void RemapTable::apply_border(const ImageU8& raw, ImageU8& out) const {
  const int channels = raw.channels;
  const auto tap = [&](int x, int y, int c) -> int {
    return x >= 0 && y >= 0 && x < raw_width_ && y < raw_height_ ? raw.at(x, y, c) : 0;
  };
  for (const BorderPixel& b : border_)
    for (int c = 0; c < channels; ++c)
      out.pixels[static_cast<std::size_t>(b.index) * channels + c] = simd::bilinear_blend(
          tap(b.x, b.y, c), tap(b.x + 1, b.y, c), tap(b.x, b.y + 1, c), tap(b.x + 1, b.y + 1, c), b.frac_x, b.frac_y);
}

Rectifier::Rectifier(const StereoCalibration& calibration, int width, int height)
    : calibration_(with_rectification(calibration)),
      rig_(rectified_rig(calibration_, width, height)),
      left_(calibration_.left, calibration_.R1, scaled_projection(calibration_.P1, calibration_, width, height),
            calibration_.width, calibration_.height, width, height),
      right_(calibration_.right, calibration_.R2, scaled_projection(calibration_.P2, calibration_, width, height),
             calibration_.width, calibration_.height, width, height) {}

void Rectifier::rectify(const ImageU8& left_raw, const ImageU8& right_raw, ImageU8& left, ImageU8& right) const {
  require_pixels(left_raw, "left");
  require_pixels(right_raw, "right");
  require_image_size(calibration_, left_raw.width, left_raw.height);
  require_image_size(calibration_, right_raw.width, right_raw.height);
  left_.apply(left_raw, left);
  right_.apply(right_raw, right);
}

}  // namespace sh

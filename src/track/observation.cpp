#include "track/observation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/buffer_list.hpp"
#include "core/error.hpp"
#include "segment/finger_direction.hpp"

namespace sh::track {
namespace {

// Beyond the mask's box the silhouette distance grows from this margin (px): far enough
// that a sphere that far off is clearly wrong.
constexpr int kMargin = 48;
constexpr float kFar = 1e6f;
constexpr float kDiagonal = 1.41421356f;

std::string size_text(int w, int h) {
  std::string s = std::to_string(w);
  s += "x";
  s += std::to_string(h);
  return s;
}

void check_size(const char* what, int w, int h, int channels, const CameraModel& c) {
  if (w == c.width && h == c.height && channels == 1) return;
  std::string m = what;
  m += " is ";
  m += size_text(w, h);
  m += " with ";
  m += std::to_string(channels);
  m += " channel(s); the camera is ";
  m += size_text(c.width, c.height);
  m += " with 1";
  throw Error(m);
}

// One row of a chamfer pass: first from the row before (independent per pixel, so it
// vectorises), then along the row (serial).
void chamfer_row(float* __restrict row, const float* __restrict before, int n, bool forward) {
  for (int x = 0; x < n; ++x) {
    float v = std::min(row[x], before[x] + 1.0f);
    if (x > 0) v = std::min(v, before[x - 1] + kDiagonal);
    if (x + 1 < n) v = std::min(v, before[x + 1] + kDiagonal);
    row[x] = v;
  }
  if (forward)
    for (int x = 1; x < n; ++x) row[x] = std::min(row[x], row[x - 1] + 1.0f);
  else
    for (int x = n - 2; x >= 0; --x) row[x] = std::min(row[x], row[x + 1] + 1.0f);
}

// Two-pass chamfer distance (steps 1 and sqrt 2) over [x0, x1) x [y0, y1) of a buffer in
// full-image layout; cells outside the region count as infinitely far.
void chamfer(std::vector<float>& d, int stride, int x0, int y0, int x1, int y1) {
  auto row = [&](int y) { return d.data() + static_cast<std::size_t>(y) * stride + x0; };
  const int n = x1 - x0;
  for (int x = 1; x < n; ++x) row(y0)[x] = std::min(row(y0)[x], row(y0)[x - 1] + 1.0f);
  for (int y = y0 + 1; y < y1; ++y) chamfer_row(row(y), row(y - 1), n, true);
  for (int x = n - 2; x >= 0; --x) row(y1 - 1)[x] = std::min(row(y1 - 1)[x], row(y1 - 1)[x + 1] + 1.0f);
  for (int y = y1 - 2; y >= y0; --y) chamfer_row(row(y), row(y + 1), n, false);
}

}  // namespace

void CameraModel::validate() const {
  if (width < 16 || height < 16) {
    std::string m = "camera size ";
    m += size_text(width, height);
    m += " is too small (at least 16x16)";
    throw Error(m);
  }
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy))
    throw Error("camera focal lengths must be positive and finite");
  if (!std::isfinite(cx) || !std::isfinite(cy)) throw Error("camera principal point must be finite");
}

Observation::Observation(const CameraModel& camera, int max_points, int min_points)
    : camera_(validated(camera)), max_points_(max_points), min_points_(min_points) {
  if (max_points < 1 || min_points < 1 || min_points > max_points) {
    std::string m = "observation points: need 1 <= min_points <= max_points; got min ";
    m += std::to_string(min_points);
    m += ", max ";
    m += std::to_string(max_points);
    throw Error(m);
  }
  x_.resize(max_points);
  y_.resize(max_points);
  z_.resize(max_points);
  const std::size_t n = static_cast<std::size_t>(camera.width) * camera.height;
  outside_.resize(n);
  inside_.resize(n);
}

void Observation::set(const ImageU8& mask, const ImageF32& depth_mm) {
  check_size("hand mask", mask.width, mask.height, mask.channels, camera_);
  check_size("depth image", depth_mm.width, depth_mm.height, depth_mm.channels, camera_);
  mask_ = &mask;
  depth_ = &depth_mm;
  const int w = camera_.width, h = camera_.height;

  // The mask's box and the hand pixels with depth.
  int bx0 = w, by0 = h, bx1 = -1, by1 = -1;
  valid_ = 0;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* m = mask.row(y);
    const float* d = depth_mm.row(y);
    for (int x = 0; x < w; ++x)
      if (m[x] == 255) {
        bx0 = std::min(bx0, x);
        bx1 = std::max(bx1, x);
        by0 = std::min(by0, y);
        by1 = std::max(by1, y);
        valid_ += d[x] > 0;
      }
  }
  count_ = 0;
  if (bx1 < 0) {
    x0_ = y0_ = x1_ = y1_ = 0;
    return;
  }
  x0_ = std::max(0, bx0 - kMargin);
  x1_ = std::min(w, bx1 + 1 + kMargin);
  y0_ = std::max(0, by0 - kMargin);
  y1_ = std::min(h, by1 + 1 + kMargin);

  // Every k-th valid pixel, k real, so the points spread evenly over the hand.
  const int take = std::min(valid_, max_points_);
  if (take > 0) {
    const double step = static_cast<double>(valid_) / take;
    int seen = 0;
    double next = 0.5 * step;
    for (int y = by0; y <= by1 && count_ < take; ++y) {
      const std::uint8_t* m = mask.row(y);
      const float* d = depth_mm.row(y);
      for (int x = bx0; x <= bx1 && count_ < take; ++x) {
        if (m[x] != 255 || !(d[x] > 0)) continue;
        if (seen++ < static_cast<int>(next)) continue;
        next += step;
        const float z = d[x];
        x_[count_] = (static_cast<float>(x) - camera_.cx) * z / camera_.fx;
        y_[count_] = (static_cast<float>(y) - camera_.cy) * z / camera_.fy;
        z_[count_] = z;
        ++count_;
      }
    }
  }
  distance_transforms();
  if (has_hand()) {
    estimate_palm();
    estimate_axes();
    estimate_finger_direction();
  }
}

void Observation::distance_transforms() {
  const int w = camera_.width;
  for (int y = y0_; y < y1_; ++y) {
    const std::uint8_t* m = mask_->row(y);
    float* out = outside_.data() + static_cast<std::size_t>(y) * w;
    float* in = inside_.data() + static_cast<std::size_t>(y) * w;
    for (int x = x0_; x < x1_; ++x) {
      out[x] = m[x] == 255 ? 0.0f : kFar;
      in[x] = m[x] == 255 ? kFar : 0.0f;
    }
  }
  chamfer(outside_, w, x0_, y0_, x1_, y1_);
  // The image border counts as background for the inside distance.
  for (int y = y0_; y < y1_; ++y)
    for (int x = x0_; x < x1_; ++x)
      if (x == 0 || y == 0 || x == w - 1 || y == camera_.height - 1) inside_[static_cast<std::size_t>(y) * w + x] = 0;
  chamfer(inside_, w, x0_, y0_, x1_, y1_);
}

float Observation::silhouette_distance(int u, int v) const {
  if (u >= x0_ && u < x1_ && v >= y0_ && v < y1_) return outside_[static_cast<std::size_t>(v) * camera_.width + u];
  const int dx = std::max({x0_ - u, u - (x1_ - 1), 0}), dy = std::max({y0_ - v, v - (y1_ - 1), 0});
  return static_cast<float>(kMargin + std::max(dx, dy));
}

bool Observation::on_hand(int u, int v) const {
  return mask_ && u >= 0 && v >= 0 && u < camera_.width && v < camera_.height && mask_->at(u, v) == 255;
}

float Observation::depth(int u, int v) const {
  if (!depth_ || u < 0 || v < 0 || u >= camera_.width || v >= camera_.height) return 0;
  return depth_->at(u, v);
}

void Observation::estimate_palm() {
  const int w = camera_.width;
  int bu = x0_, bv = y0_;
  float best = -1;
  for (int y = y0_; y < y1_; ++y)
    for (int x = x0_; x < x1_; ++x) {
      const float d = inside_[static_cast<std::size_t>(y) * w + x];
      if (d > best) {
        best = d;
        bu = x;
        bv = y;
      }
    }
  // The surface depth: a far quantile over the inner part of the inscribed disc, since
  // folded fingers and the thumb often lie across the palm in front of it.
  const int r = std::max(1, static_cast<int>(0.6f * best));
  const int stride = std::max(2, static_cast<int>(std::ceil(2.0f * static_cast<float>(r) / std::sqrt(kPalmSamples))));
  int n = 0;
  for (int y = std::max(0, bv - r); y <= std::min(camera_.height - 1, bv + r); y += stride)
    for (int x = std::max(0, bu - r); x <= std::min(w - 1, bu + r); x += stride) {
      const float z = depth(x, y);
      if ((x - bu) * (x - bu) + (y - bv) * (y - bv) <= r * r && on_hand(x, y) && z > 0 && n < kPalmSamples)
        palm_depths_[n++] = z;
    }
  float z = 0;
  if (n > 0) {
    const auto at = palm_depths_.begin() + (7 * n) / 10;
    std::nth_element(palm_depths_.begin(), at, palm_depths_.begin() + n);
    z = *at;
  } else {
    for (int i = 0; i < count_; ++i) z += z_[i];
    z /= static_cast<float>(count_);
  }
  palm_surface_ = Eigen::Vector3f((static_cast<float>(bu) - camera_.cx) * z / camera_.fx,
                                  (static_cast<float>(bv) - camera_.cy) * z / camera_.fy, z);
  palm_radius_mm_ = best * z / camera_.fx;
  palm_u_ = bu;
  palm_v_ = bv;
  palm_radius_px_ = best;
}

void Observation::estimate_finger_direction() {
  float ux = 0, uy = 0;
  has_finger_direction_ =
      sh::finger_direction(inside_.data(), camera_.width, x0_, y0_, x1_, y1_, static_cast<float>(palm_u_),
                           static_cast<float>(palm_v_), palm_radius_px_, 1.0f, 0.5f, ux, uy);
  finger_direction_ = has_finger_direction_ ? Eigen::Vector2f(ux, uy) : Eigen::Vector2f::Zero();
}

void Observation::estimate_axes() {
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  for (int i = 0; i < count_; ++i) mean += Eigen::Vector3f(x_[i], y_[i], z_[i]);
  mean /= static_cast<float>(count_);
  Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
  for (int i = 0; i < count_; ++i) {
    const Eigen::Vector3f d = Eigen::Vector3f(x_[i], y_[i], z_[i]) - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig(cov);
  // Eigen sorts the eigenvalues ascending: reverse for largest first.
  for (int c = 0; c < 3; ++c) axes_.col(c) = eig.eigenvectors().col(2 - c);
  centroid_ = mean;
}

void Observation::account(BufferList& buffers) const {
  buffers.add("points", heap_bytes(x_) + heap_bytes(y_) + heap_bytes(z_));
  buffers.add("inside and outside distances", heap_bytes(outside_) + heap_bytes(inside_));
}

}  // namespace sh::track

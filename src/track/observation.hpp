#pragma once
#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "image/image.hpp"

namespace sh {
class BufferList;
}

namespace sh::track {

// Pinhole intrinsics of the view the mask and depth are in (the left camera).
struct CameraModel {
  int width = 0, height = 0;
  float fx = 0, fy = 0, cx = 0, cy = 0;
  void validate() const;  // throws sh::Error naming the bad value
};

// What one frame shows of the hand, in fixed buffers: sub-sampled 3D hand points, the
// mask's distance transforms, the depth image (by reference) and rough palm estimates.
class Observation {
 public:
  explicit Observation(const CameraModel& camera, int max_points = 256, int min_points = 40);
  // mask: 255 = hand; depth_mm: <= 0 = no reading. Both must outlive the next set().
  // Never allocates; throws sh::Error on images of the wrong size.
  void set(const ImageU8& mask, const ImageF32& depth_mm);
  void account(BufferList& buffers) const;

  const CameraModel& camera() const { return camera_; }
  bool has_hand() const { return count_ >= min_points_; }
  int valid_points() const { return valid_; }  // hand pixels with depth, before sub-sampling
  // The sub-sampled hand points (mm), structure of arrays.
  int size() const { return count_; }
  std::span<const float> xs() const { return {x_.data(), static_cast<std::size_t>(count_)}; }
  std::span<const float> ys() const { return {y_.data(), static_cast<std::size_t>(count_)}; }
  std::span<const float> zs() const { return {z_.data(), static_cast<std::size_t>(count_)}; }

  // Distance (px, chamfer) from a pixel to the nearest hand pixel; 0 on the hand.
  float silhouette_distance(int u, int v) const;
  bool on_hand(int u, int v) const;
  float depth(int u, int v) const;  // <= 0: none (or outside the image)

  // Palm estimates: the mask pixel deepest inside the silhouette, the observed surface
  // there and the inscribed radius; the hand points' centroid and principal axes
  // (columns: largest spread first, so the last is the normal of a flat hand).
  Eigen::Vector3f palm_surface() const { return palm_surface_; }
  float palm_radius_mm() const { return palm_radius_mm_; }
  Eigen::Vector3f centroid() const { return centroid_; }
  Eigen::Matrix3f axes() const { return axes_; }
  // The image direction from the palm towards the fingers: the thin part of the mask's
  // medial axis outside the palm's circle. None when no finger stands out (a fist).
  bool has_finger_direction() const { return has_finger_direction_; }
  Eigen::Vector2f finger_direction() const { return finger_direction_; }

 private:
  void distance_transforms();
  void estimate_palm();
  void estimate_axes();
  void estimate_finger_direction();

  CameraModel camera_;
  int max_points_, min_points_;
  const ImageU8* mask_ = nullptr;
  const ImageF32* depth_ = nullptr;
  std::vector<float> x_, y_, z_;
  std::vector<float> outside_, inside_;    // full-image layout, valid inside the region
  int x0_ = 0, y0_ = 0, x1_ = 0, y1_ = 0;  // region: the mask's box plus a margin, [x0, x1)
  int count_ = 0, valid_ = 0;
  Eigen::Vector3f palm_surface_ = Eigen::Vector3f::Zero(), centroid_ = Eigen::Vector3f::Zero();
  Eigen::Matrix3f axes_ = Eigen::Matrix3f::Identity();
  float palm_radius_mm_ = 0;
  int palm_u_ = 0, palm_v_ = 0;
  float palm_radius_px_ = 0;
  bool has_finger_direction_ = false;
  Eigen::Vector2f finger_direction_ = Eigen::Vector2f::Zero();
  static constexpr int kPalmSamples = 1024;
  std::array<float, kPalmSamples> palm_depths_{};
};

}  // namespace sh::track

#include "rectify/rectification.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace sh {

namespace {

using Matrix3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Matrix3 to_matrix(const std::array<double, 9>& a) {
  return Eigen::Map<const Matrix3>(a.data());
}

std::array<double, 9> to_array(const Matrix3& m) {
  std::array<double, 9> a{};
  Eigen::Map<Matrix3>(a.data()) = m;
  return a;
}

Matrix3 rotation_of(const Eigen::Vector3d& rotation_vector) {
  const double angle = rotation_vector.norm();
  if (angle == 0.0) return Matrix3::Identity();
  return Eigen::AngleAxisd(angle, rotation_vector / angle).toRotationMatrix();
}

Eigen::Vector3d rotation_vector_of(const Matrix3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// The focal length both rectified cameras share: the mean of their vertical ones, as
// OpenCV 4's stereoRectify takes it.
double shared_focal(const StereoCalibration& c) {
  return 0.5 * (c.left.K[4] + c.right.K[4]);
}

// The principal point that centres the camera's rectified image corners (stereoRectify).
PixelPoint centring_principal_point(const StereoCalibration& c, const CameraIntrinsics& camera, const Matrix3& R,
                                    double focal) {
  const double nx = c.width, ny = c.height;
  double sum_x = 0.0, sum_y = 0.0;
  for (int i = 0; i < 4; ++i) {
    const PixelPoint n = undistort_to_normalised(camera, (i % 2) * (nx - 1), (i / 2) * (ny - 1));
    const Eigen::Vector3d p = R * Eigen::Vector3d(n.x, n.y, 1.0);
    sum_x += focal * p.x() / p.z();
    sum_y += focal * p.y() / p.z();
  }
  return {(nx - 1) / 2 - sum_x / 4, (ny - 1) / 2 - sum_y / 4};
}

}  // namespace

PixelPoint distort(const CameraIntrinsics& camera, double x, double y) {
  const auto& k = camera.distortion;  // k1 k2 p1 p2 k3 k4 k5 k6
  const double r2 = x * x + y * y;
  const double radial = (1.0 + ((k[4] * r2 + k[1]) * r2 + k[0]) * r2) / (1.0 + ((k[7] * r2 + k[6]) * r2 + k[5]) * r2);
  const double xd = x * radial + 2.0 * k[2] * x * y + k[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + k[2] * (r2 + 2.0 * y * y) + 2.0 * k[3] * x * y;
  const auto& K = camera.K;
  return {K[0] * xd + K[2], K[4] * yd + K[5]};
}

PixelPoint undistort_to_normalised(const CameraIntrinsics& camera, double u, double v) {
  const auto& k = camera.distortion;
  const auto& K = camera.K;
  const double y0 = (v - K[5]) / K[4];
  const double x0 = (u - K[2]) / K[0];
  double x = x0, y = y0;
  for (int iteration = 0; iteration < 5; ++iteration) {
    const double r2 = x * x + y * y;
    const double inverse_radial =
        (1.0 + ((k[7] * r2 + k[6]) * r2 + k[5]) * r2) / (1.0 + ((k[4] * r2 + k[1]) * r2 + k[0]) * r2);
    const double dx = 2.0 * k[2] * x * y + k[3] * (r2 + 2.0 * x * x);
    const double dy = k[2] * (r2 + 2.0 * y * y) + 2.0 * k[3] * x * y;
    x = (x0 - dx) * inverse_radial;
    y = (y0 - dy) * inverse_radial;
  }
  return {x, y};
}

void stereo_rectify(StereoCalibration& c) {
  const Eigen::Vector3d T(c.T[0], c.T[1], c.T[2]);
  if (std::abs(T.x()) < std::abs(T.y()))
    throw Error(c.source + ": field T: a vertical rig; only side-by-side cameras are supported");
  if (!(T.x() < 0.0))
    throw Error(c.source + ": field T: the right camera must sit to the right of the left one (T.x < 0)");
  // Split R into two half rotations, then turn both so the baseline is the x axis.
  const Matrix3 half = rotation_of(-0.5 * rotation_vector_of(to_matrix(c.R)));
  const Eigen::Vector3d t = half * T;
  const Eigen::Vector3d axis = t.cross(Eigen::Vector3d(t.x() > 0.0 ? 1.0 : -1.0, 0.0, 0.0));
  const double axis_norm = axis.norm();
  Matrix3 align = Matrix3::Identity();
  if (axis_norm > 0.0) align = rotation_of(axis * (std::acos(std::abs(t.x()) / t.norm()) / axis_norm));
  const Matrix3 R1 = align * half.transpose();
  const Matrix3 R2 = align * half;
  const double baseline_x = (R2 * T).x();

  const double focal = shared_focal(c);
  const PixelPoint left_centre = centring_principal_point(c, c.left, R1, focal);
  const PixelPoint right_centre = centring_principal_point(c, c.right, R2, focal);
  // Zero disparity at infinity: both cameras take the mean principal point.
  const double cx = 0.5 * (left_centre.x + right_centre.x);
  const double cy = 0.5 * (left_centre.y + right_centre.y);
  c.R1 = to_array(R1);
  c.R2 = to_array(R2);
  c.P1 = {focal, 0.0, cx, 0.0, 0.0, focal, cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  c.P2 = c.P1;
  c.P2[3] = baseline_x * focal;
  c.rectified = true;
}

std::array<double, 12> scaled_projection(const std::array<double, 12>& P, const StereoCalibration& c, int width,
                                         int height) {
  std::array<double, 12> scaled = P;
  const double sx = static_cast<double>(width) / c.width, sy = static_cast<double>(height) / c.height;
  for (int i = 0; i < 4; ++i) {
    scaled[i] *= sx;
    scaled[4 + i] *= sy;
  }
  return scaled;
}

StereoRig rectified_rig(const StereoCalibration& c, int width, int height) {
  const auto P1 = scaled_projection(c.P1, c, width, height);
  const auto P2 = scaled_projection(c.P2, c, width, height);
  const double tolerance = 1e-3;
  if (std::abs(P1[2] - P2[2]) > tolerance || std::abs(P1[6] - P2[6]) > tolerance || std::abs(P1[0] - P2[0]) > tolerance)
    throw Error(c.source +
                ": field P2: its focal length and principal point differ from P1's; rectify with "
                "zero disparity at infinity (CALIB_ZERO_DISPARITY)");
  StereoRig rig;
  rig.width = width;
  rig.height = height;
  rig.fx = static_cast<float>(P1[0]);
  rig.fy = static_cast<float>(P1[5]);
  rig.cx = static_cast<float>(P1[2]);
  rig.cy = static_cast<float>(P1[6]);
  rig.baseline_mm = static_cast<float>(-P2[3] / P2[0]);
  rig.validate();
  return rig;
}

}  // namespace sh

#pragma once
#include "input/rig.hpp"
#include "rectify/calibration.hpp"

namespace sh {

struct PixelPoint {
  double x = 0.0, y = 0.0;
};

// OpenCV's lens model: the pixel a normalised point (x, y, 1) of the camera images at.
PixelPoint distort(const CameraIntrinsics& camera, double x, double y);
// Its inverse by fixed-point iteration, as OpenCV's undistortPoints (5 iterations).
PixelPoint undistort_to_normalised(const CameraIntrinsics& camera, double u, double v);

// stereoRectify's Bouguet rectification with CALIB_ZERO_DISPARITY and alpha = -1 (no
// rescaling to hide or show the black border): fills R1, R2, P1, P2 and sets rectified.
// Horizontal rigs only, the right camera to the right of the left one.
void stereo_rectify(StereoCalibration& calibration);

// The rectified pair's rig for images of width x height (P1 and P2 scaled from the
// calibration's size). Throws sh::Error if P1 and P2 do not share the principal point.
StereoRig rectified_rig(const StereoCalibration& calibration, int width, int height);

// P scaled from the calibration's image size to width x height.
std::array<double, 12> scaled_projection(const std::array<double, 12>& P, const StereoCalibration& calibration,
                                         int width, int height);

}  // namespace sh

#pragma once
#include <array>
#include <string>

namespace sh {

// One camera of a calibration, in OpenCV's model: K = [fx 0 cx; 0 fy cy; 0 0 1] (row
// major) and distortion k1, k2, p1, p2, k3, k4, k5, k6 (plumb-bob fills the first five;
// missing terms are 0).
struct CameraIntrinsics {
  std::array<double, 9> K{};
  std::array<double, 8> distortion{};
};

// A stereo calibration as stereoCalibrate gives it: X_right = R X_left + T (T in mm).
// With `rectified`, also stereoRectify's R1, R2 (3x3) and P1, P2 (3x4, row major) for
// images of the calibration's size.
struct StereoCalibration {
  std::string source;  // the file(s) it was read from, for messages
  int width = 0;
  int height = 0;
  CameraIntrinsics left, right;
  std::array<double, 9> R{};
  std::array<double, 3> T{};
  bool rectified = false;
  std::array<double, 9> R1{}, R2{};
  std::array<double, 12> P1{}, P2{};
};

// `spec` is one OpenCV FileStorage YAML file (stereoCalibrate / stereoRectify's fields)
// or two ROS camera_info YAML files, "left.yaml,right.yaml". Throws sh::Error naming the
// file and the field that is missing, misshapen or not finite.
StereoCalibration read_calibration(const std::string& spec);
StereoCalibration read_opencv_calibration(const std::string& path);
StereoCalibration read_ros_calibration(const std::string& left_path, const std::string& right_path);
// The same from the files' text; `path` names the file in messages.
StereoCalibration opencv_calibration_from_text(const std::string& text, const std::string& path);
StereoCalibration ros_calibration_from_text(const std::string& left_text, const std::string& left_path,
                                            const std::string& right_text, const std::string& right_path);

// Throws sh::Error naming the calibration's file when the camera gives another size.
void require_image_size(const StereoCalibration& calibration, int width, int height);

}  // namespace sh

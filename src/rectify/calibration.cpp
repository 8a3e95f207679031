#include "rectify/calibration.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.hpp"

namespace sh {

namespace {

// Where a value came from, for messages: "left.yaml: field K1: ...".
struct Where {
  const std::string& file;
  std::string field;

  Error error(const std::string& what) const { return Error(file + ": field " + field + ": " + what); }
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the calibration file");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

YAML::Node parse_yaml(std::string yaml, const std::string& where) {
  // OpenCV's FileStorage writes "%YAML:1.0" as its first line, not a valid YAML
  // directive ("%YAML 1.0"); yaml-cpp 0.7 skips it as an unknown one, other parsers
  // reject it: drop that line (keeping the line count for messages) rather than rely on it.
  if (yaml.rfind("%YAML:", 0) == 0) yaml.erase(0, yaml.find('\n'));
  try {
    YAML::Node root = YAML::Load(yaml);
    if (!root.IsMap()) throw Error(where + ": not a YAML mapping of calibration fields");
    return root;
  } catch (const YAML::Exception& e) {
    throw Error(where + ": not valid YAML: " + e.what());
  }
}

YAML::Node required(const YAML::Node& root, const Where& where) {
  const YAML::Node node = root[where.field];
  if (!node) throw where.error("missing");
  return node;
}

double finite_number(const YAML::Node& node, const Where& where) {
  double value = 0.0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    throw where.error("'" + (node.IsScalar() ? node.Scalar() : std::string("?")) + "' is not a number");
  }
  if (!std::isfinite(value)) throw where.error("value " + node.Scalar() + " is not finite");
  return value;
}

int integer(const YAML::Node& node, const Where& where) {
  try {
    return node.as<int>();
  } catch (const YAML::Exception&) {
    throw where.error("expected an integer");
  }
}

struct Matrix {
  int rows = 0, cols = 0;
  std::vector<double> data;
};

// An OpenCV matrix (`!!opencv-matrix` with rows, cols, dt, data) or ROS's rows/cols/data.
Matrix read_matrix(const YAML::Node& root, const Where& where) {
  const YAML::Node node = required(root, where);
  if (!node.IsMap() || !node["rows"] || !node["cols"] || !node["data"])
    throw where.error("expected a matrix with rows, cols and data");
  Matrix m{integer(node["rows"], where), integer(node["cols"], where), {}};
  const YAML::Node data = node["data"];
  if (!data.IsSequence()) throw where.error("data is not a sequence");
  if (m.rows < 1 || m.cols < 1 || data.size() != static_cast<std::size_t>(m.rows) * m.cols)
    throw where.error(std::to_string(data.size()) + " values for a " + std::to_string(m.rows) + "x" +
                      std::to_string(m.cols) + " matrix");
  for (const YAML::Node& v : data) m.data.push_back(finite_number(v, where));
  return m;
}

template <std::size_t N>
std::array<double, N> read_shaped(const YAML::Node& root, const Where& where, int rows, int cols) {
  const Matrix m = read_matrix(root, where);
  // A vector may be written as a row or as a column.
  const bool vector_either_way =
      (rows == 1 || cols == 1) && m.rows * m.cols == rows * cols && (m.rows == 1 || m.cols == 1);
  if (!(m.rows == rows && m.cols == cols) && !vector_either_way)
    throw where.error("is " + std::to_string(m.rows) + "x" + std::to_string(m.cols) + ", expected " +
                      std::to_string(rows) + "x" + std::to_string(cols));
  std::array<double, N> a{};
  for (std::size_t i = 0; i < N; ++i) a[i] = m.data[i];
  return a;
}

std::array<double, 8> read_distortion(const YAML::Node& root, const Where& where) {
  const Matrix m = read_matrix(root, where);
  const int n = m.rows * m.cols;
  if ((m.rows != 1 && m.cols != 1) || (n != 4 && n != 5 && n != 8 && n != 12 && n != 14))
    throw where.error("is " + std::to_string(m.rows) + "x" + std::to_string(m.cols) +
                      ", expected 4, 5, 8, 12 or 14 coefficients (k1 k2 p1 p2 [k3 [k4 k5 k6 [s1..s4 [tx ty]]]])");
  // stereoCalibrate writes all 14 terms even when it estimated only 8: the rest are 0.
  for (int i = 8; i < n; ++i)
    if (m.data[i] != 0.0) throw where.error("thin-prism and tilt terms (s1..s4, tx, ty) are not supported");
  std::array<double, 8> d{};
  for (int i = 0; i < std::min(n, 8); ++i) d[i] = m.data[i];
  return d;
}

std::array<double, 9> read_camera_matrix(const YAML::Node& root, const Where& where) {
  const auto K = read_shaped<9>(root, where, 3, 3);
  if (!(K[0] > 0.0) || !(K[4] > 0.0)) throw where.error("focal lengths must be positive");
  if (K[1] != 0.0 || K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0)
    throw where.error("not a camera matrix without skew (expected [fx 0 cx; 0 fy cy; 0 0 1])");
  return K;
}

// A rotation to within what a file's printed digits keep: R R^T = I and det R = +1.
std::array<double, 9> read_rotation(const YAML::Node& root, const Where& where) {
  const auto R = read_shaped<9>(root, where, 3, 3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double dot = 0.0;
      for (int k = 0; k < 3; ++k) dot += R[3 * i + k] * R[3 * j + k];
      if (std::abs(dot - (i == j ? 1.0 : 0.0)) > 1e-3) throw where.error("not a rotation (R R^T is not I)");
    }
  const double det =
      R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) + R[2] * (R[3] * R[7] - R[4] * R[6]);
  if (det < 0.0) throw where.error("not a rotation (a reflection: its determinant is -1)");
  return R;
}

std::array<double, 12> read_projection(const YAML::Node& root, const Where& where) {
  const auto P = read_shaped<12>(root, where, 3, 4);
  if (!(P[0] > 0.0) || !(P[5] > 0.0)) throw where.error("focal lengths must be positive");
  return P;
}

void check_size(int width, int height, const std::string& file, const std::string& field) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw Error(file + ": field " + field + ": " + std::to_string(width) + "x" + std::to_string(height) +
                " is out of range (16..8192 per side)");
}

// OpenCV writes a cv::Size as [width, height]; other writers use two integer fields.
void read_opencv_size(const YAML::Node& root, const std::string& path, StereoCalibration& c) {
  for (const char* name : {"image_size", "imageSize"}) {
    const YAML::Node node = root[name];
    if (!node) continue;
    const Where where{path, name};
    if (!node.IsSequence() || node.size() != 2) throw where.error("expected [width, height]");
    c.width = integer(node[0], where);
    c.height = integer(node[1], where);
    check_size(c.width, c.height, path, name);
    return;
  }
  if (!root["image_width"]) throw Where{path, "image_size"}.error("missing (or image_width and image_height)");
  c.width = integer(required(root, {path, "image_width"}), {path, "image_width"});
  c.height = integer(required(root, {path, "image_height"}), {path, "image_height"});
  check_size(c.width, c.height, path, "image_width, image_height");
}

// stereoCalibrate's outputs are K1/D1; OpenCV's stereo_calib sample names them M1/M2.
std::string camera_field(const YAML::Node& root, const char* name, const char* alias) {
  return root[name] || !root[alias] ? name : alias;
}

}  // namespace

StereoCalibration opencv_calibration_from_text(const std::string& text, const std::string& path) {
  const YAML::Node root = parse_yaml(text, path);
  StereoCalibration c;
  c.source = path;
  read_opencv_size(root, path, c);
  c.left.K = read_camera_matrix(root, {path, camera_field(root, "K1", "M1")});
  c.left.distortion = read_distortion(root, {path, "D1"});
  c.right.K = read_camera_matrix(root, {path, camera_field(root, "K2", "M2")});
  c.right.distortion = read_distortion(root, {path, "D2"});
  c.R = read_rotation(root, {path, "R"});
  c.T = read_shaped<3>(root, {path, "T"}, 3, 1);
  const bool any = root["R1"] || root["R2"] || root["P1"] || root["P2"];
  if (any) {
    c.R1 = read_rotation(root, {path, "R1"});
    c.R2 = read_rotation(root, {path, "R2"});
    c.P1 = read_projection(root, {path, "P1"});
    c.P2 = read_projection(root, {path, "P2"});
    c.rectified = true;
  }
  return c;
}

namespace {

struct RosCamera {
  int width = 0, height = 0;
  CameraIntrinsics intrinsics;
  std::array<double, 9> R{};
  std::array<double, 12> P{};
};

RosCamera ros_camera_from_text(const std::string& text, const std::string& path) {
  const YAML::Node root = parse_yaml(text, path);
  RosCamera cam;
  cam.width = integer(required(root, {path, "image_width"}), {path, "image_width"});
  cam.height = integer(required(root, {path, "image_height"}), {path, "image_height"});
  check_size(cam.width, cam.height, path, "image_width, image_height");
  cam.intrinsics.K = read_camera_matrix(root, {path, "camera_matrix"});
  const Where model{path, "distortion_model"};
  const YAML::Node model_node = required(root, model);
  if (!model_node.IsScalar()) throw model.error("expected a name");
  const std::string name = model_node.Scalar();
  if (name != "plumb_bob" && name != "rational_polynomial")
    throw model.error("'" + name + "' is not supported (plumb_bob or rational_polynomial)");
  cam.intrinsics.distortion = read_distortion(root, {path, "distortion_coefficients"});
  cam.R = read_rotation(root, {path, "rectification_matrix"});
  cam.P = read_projection(root, {path, "projection_matrix"});
  return cam;
}

std::array<double, 9> transpose_times(const std::array<double, 9>& a, const std::array<double, 9>& b) {
  std::array<double, 9> m{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) m[3 * r + c] += a[3 * k + r] * b[3 * k + c];
  return m;
}

}  // namespace

StereoCalibration ros_calibration_from_text(const std::string& left_text, const std::string& left_path,
                                            const std::string& right_text, const std::string& right_path) {
  const RosCamera left = ros_camera_from_text(left_text, left_path);
  const RosCamera right = ros_camera_from_text(right_text, right_path);
  if (right.width != left.width || right.height != left.height)
    throw Error(right_path + ": field image_width, image_height: " + std::to_string(right.width) + "x" +
                std::to_string(right.height) + " does not match the left camera's " + std::to_string(left.width) + "x" +
                std::to_string(left.height) + " (" + left_path + ")");
  StereoCalibration c;
  c.source = left_path + "," + right_path;
  c.width = left.width;
  c.height = left.height;
  c.left = left.intrinsics;
  c.right = right.intrinsics;
  c.rectified = true;
  c.R1 = left.R;
  c.R2 = right.R;
  c.P1 = left.P;
  c.P2 = right.P;
  // ROS keeps the extrinsics in the projections: the right camera sits at
  // (Tx / fx', 0, 0) in the rectified frame, so R = R2^T R1 and T = R2^T (Tx / fx', 0, 0).
  c.R = transpose_times(right.R, left.R);
  const double shift = right.P[3] / right.P[0];
  for (int r = 0; r < 3; ++r) c.T[r] = right.R[3 * 0 + r] * shift;
  return c;
}

StereoCalibration read_opencv_calibration(const std::string& path) {
  return opencv_calibration_from_text(read_text(path), path);
}

StereoCalibration read_ros_calibration(const std::string& left_path, const std::string& right_path) {
  const std::string left = read_text(left_path);
  const std::string right = read_text(right_path);
  return ros_calibration_from_text(left, left_path, right, right_path);
}

StereoCalibration read_calibration(const std::string& spec) {
  const auto comma = spec.find(',');
  if (comma == std::string::npos) return read_opencv_calibration(spec);
  return read_ros_calibration(spec.substr(0, comma), spec.substr(comma + 1));
}

void require_image_size(const StereoCalibration& calibration, int width, int height) {
  if (width != calibration.width || height != calibration.height)
    throw Error(calibration.source + ": field image size: the calibration is for " + std::to_string(calibration.width) +
                "x" + std::to_string(calibration.height) + " images, the camera gives " + std::to_string(width) + "x" +
                std::to_string(height));
}

}  // namespace sh

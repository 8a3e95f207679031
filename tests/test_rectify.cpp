// Calibration files (OpenCV FileStorage and ROS camera_info), the Bouguet rectification
// and the rectifier's tables on small generated rigs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "core/error.hpp"
#include "rectify/calibration.hpp"
#include "rectify/rectification.hpp"
#include "rectify/rectifier.hpp"

namespace {

namespace fs = std::filesystem;

fs::path scratch_dir() {
  const fs::path dir = fs::temp_directory_path() / ("stereohand-test-rectify-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string write_file(const std::string& name, const std::string& text) {
  const fs::path path = scratch_dir() / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string opencv_matrix(int rows, int cols, const std::string& data) {
  return "!!opencv-matrix\n   rows: " + std::to_string(rows) + "\n   cols: " + std::to_string(cols) +
         "\n   dt: d\n   data: [ " + data + " ]\n";
}

// A rotation by 1 degree about z after 0.5 degree about x, to 17 digits.
std::string small_rotation() {
  const double a = 1.0 * M_PI / 180.0, b = 0.5 * M_PI / 180.0;
  const double R[9] = {std::cos(a),
                       -std::sin(a) * std::cos(b),
                       std::sin(a) * std::sin(b),
                       std::sin(a),
                       std::cos(a) * std::cos(b),
                       -std::cos(a) * std::sin(b),
                       0.0,
                       std::sin(b),
                       std::cos(b)};
  std::string text;
  for (const double v : R) {
    char number[32];
    std::snprintf(number, sizeof number, "%.17g", v);
    text += (text.empty() ? "" : ", ") + std::string(number);
  }
  return text;
}

// The fields of an OpenCV stereo calibration file, in FileStorage's own layout.
std::map<std::string, std::string> opencv_fields() {
  return {{"image_size", "[ 64, 48 ]\n"},
          {"K1", opencv_matrix(3, 3, "60., 0., 31.5, 0., 60., 23.5, 0., 0., 1.")},
          {"D1", opencv_matrix(1, 5, "-0.1, 0.01, 0.001, -0.002, 0.")},
          {"K2", opencv_matrix(3, 3, "61., 0., 32.5, 0., 61., 24., 0., 0., 1.")},
          {"D2", opencv_matrix(1, 8, "-0.05, 0.02, 0., 0.001, 0.001, 0.01, 0., 0.")},
          {"R", opencv_matrix(3, 3, small_rotation())},
          {"T", opencv_matrix(3, 1, "-60., 0.5, 1.")}};
}

std::string opencv_text(const std::map<std::string, std::string>& fields) {
  std::string text = "%YAML:1.0\n---\n";
  for (const auto& [name, value] : fields) text += name + ": " + value;
  return text;
}

std::string opencv_file(const std::map<std::string, std::string>& fields) {
  return write_file("opencv.yml", opencv_text(fields));
}

// The message of the Error that reading `spec` throws.
std::string read_error(const std::string& spec) {
  try {
    sh::read_calibration(spec);
  } catch (const sh::Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(Calibration, ReadsOpenCvFileStorage) {
  const sh::StereoCalibration c = sh::read_calibration(opencv_file(opencv_fields()));
  EXPECT_EQ(c.width, 64);
  EXPECT_EQ(c.height, 48);
  EXPECT_EQ(c.left.K[2], 31.5);
  EXPECT_EQ(c.right.K[4], 61.0);
  EXPECT_EQ(c.left.distortion[0], -0.1);
  EXPECT_EQ(c.right.distortion[5], 0.01);
  EXPECT_EQ(c.T[0], -60.0);
  EXPECT_FALSE(c.rectified);
}

TEST(Calibration, MissingFieldNamesFileAndField) {
  auto fields = opencv_fields();
  fields.erase("D2");
  const std::string path = opencv_file(fields);
  EXPECT_EQ(read_error(path), path + ": field D2: missing");
}

TEST(Calibration, PartialRectificationNamesTheMissingField) {
  auto fields = opencv_fields();
  fields["R1"] = opencv_matrix(3, 3, "1., 0., 0., 0., 1., 0., 0., 0., 1.");
  const std::string path = opencv_file(fields);
  EXPECT_EQ(read_error(path), path + ": field R2: missing");
}

TEST(Calibration, WrongShapeNamesTheField) {
  auto fields = opencv_fields();
  fields["R"] = opencv_matrix(2, 3, "1., 0., 0., 0., 1., 0.");
  const std::string path = opencv_file(fields);
  EXPECT_EQ(read_error(path), path + ": field R: is 2x3, expected 3x3");
  fields = opencv_fields();
  fields["D1"] = opencv_matrix(1, 6, "0., 0., 0., 0., 0., 0.");
  EXPECT_NE(read_error(opencv_file(fields)).find("field D1: is 1x6, expected 4, 5, 8, 12 or 14"), std::string::npos);
  fields["D1"] = opencv_matrix(1, 14, "-0.1, 0.01, 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0.001, 0.");
  EXPECT_NE(read_error(opencv_file(fields)).find("field D1: thin-prism and tilt terms"), std::string::npos);
  fields["D1"] = opencv_matrix(14, 1, "-0.1, 0.01, 0., 0., 0., 0.2, 0., 0., 0., 0., 0., 0., 0., 0.");
  EXPECT_EQ(sh::read_calibration(opencv_file(fields)).left.distortion[5], 0.2);
  fields = opencv_fields();
  fields["T"] = opencv_matrix(3, 1, "-60., 0.5");
  EXPECT_NE(read_error(opencv_file(fields)).find("field T: 2 values for a 3x1 matrix"), std::string::npos);
}

TEST(Calibration, NonFiniteValueNamesTheField) {
  auto fields = opencv_fields();
  fields["T"] = opencv_matrix(3, 1, "-60., .nan, 1.");
  const std::string path = opencv_file(fields);
  EXPECT_EQ(read_error(path), path + ": field T: value .nan is not finite");
  fields["T"] = opencv_matrix(3, 1, "-60., .Inf, 1.");
  EXPECT_NE(read_error(opencv_file(fields)).find("field T: "), std::string::npos);
  fields["T"] = opencv_matrix(3, 1, "-60., abc, 1.");
  EXPECT_NE(read_error(opencv_file(fields)).find("field T: 'abc' is not a number"), std::string::npos);
}

TEST(Calibration, ImageSizeMustMatchTheCamera) {
  const std::string path = opencv_file(opencv_fields());
  const sh::StereoCalibration c = sh::read_calibration(path);
  EXPECT_NO_THROW(sh::require_image_size(c, 64, 48));
  try {
    sh::require_image_size(c, 640, 480);
    ADD_FAILURE() << "no error";
  } catch (const sh::Error& e) {
    EXPECT_EQ(std::string(e.what()), path +
                                         ": field image size: the calibration is for 64x48 images, the camera gives "
                                         "640x480");
  }
  const sh::Rectifier rectifier(c, 64, 48);
  sh::ImageU8 left, right;
  EXPECT_THROW(rectifier.rectify(sh::ImageU8(32, 48, 3), sh::ImageU8(64, 48, 3), left, right), sh::Error);
  auto fields = opencv_fields();
  fields["image_size"] = "[ 64 ]\n";
  EXPECT_NE(read_error(opencv_file(fields)).find("field image_size: expected [width, height]"), std::string::npos);
}

TEST(Calibration, NotYamlAndNoFileAreErrors) {
  const std::string path = write_file("broken.yml", "%YAML:1.0\nK1: [1, 2\n");
  EXPECT_NE(read_error(path).find(path + ": not valid YAML"), std::string::npos);
  EXPECT_NE(read_error("/no/such/file.yml").find("cannot open"), std::string::npos);
}

std::string ros_camera(const std::string& name, int width, double p03, const std::string& extra = "") {
  return "image_width: " + std::to_string(width) + "\nimage_height: 48\ncamera_name: " + name +
         "\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [60, 0, 31.5, 0, 60, 23.5, 0, 0, 1]\n"
         "distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n"
         "  data: [-0.1, 0.01, 0, 0, 0]\nrectification_matrix:\n  rows: 3\n  cols: 3\n"
         "  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\nprojection_matrix:\n  rows: 3\n  cols: 4\n"
         "  data: [55, 0, 30, " +
         std::to_string(p03) + ", 0, 55, 22, 0, 0, 0, 1, 0]\n" + extra;
}

TEST(Calibration, ReadsARosCameraInfoPair) {
  const std::string left = write_file("left.yaml", ros_camera("left", 64, 0.0));
  const std::string right = write_file("right.yaml", ros_camera("right", 64, -55.0 * 60.0));
  const sh::StereoCalibration c = sh::read_calibration(left + "," + right);
  EXPECT_TRUE(c.rectified);
  EXPECT_DOUBLE_EQ(c.T[0], -60.0);
  const sh::StereoRig rig = sh::Rectifier(c, 64, 48).rig();
  EXPECT_FLOAT_EQ(rig.fx, 55.0f);
  EXPECT_FLOAT_EQ(rig.cx, 30.0f);
  EXPECT_FLOAT_EQ(rig.cy, 22.0f);
  EXPECT_FLOAT_EQ(rig.baseline_mm, 60.0f);
}

TEST(Calibration, RosPairErrorsNameTheFile) {
  const std::string left = write_file("left.yaml", ros_camera("left", 64, 0.0));
  const std::string wide = write_file("wide.yaml", ros_camera("right", 80, -3300.0));
  EXPECT_NE(read_error(left + "," + wide).find(wide + ": field image_width, image_height: 80x48 does not match"),
            std::string::npos);
  std::string text = ros_camera("right", 64, -3300.0);
  text.replace(text.find("plumb_bob"), 9, "equidistant");
  const std::string fisheye = write_file("fisheye.yaml", text);
  EXPECT_NE(read_error(left + "," + fisheye).find(fisheye + ": field distortion_model: 'equidistant'"),
            std::string::npos);
  text = ros_camera("right", 64, -3300.0);
  text.erase(text.find("projection_matrix"));
  const std::string short_file = write_file("short.yaml", text);
  EXPECT_EQ(read_error(left + "," + short_file), short_file + ": field projection_matrix: missing");
}

// The fuzzer's finding: a zero projection focal length gave an infinite baseline, and
// no error named the file.
TEST(Calibration, ProjectionsAndRotationsAreChecked) {
  const std::string left = write_file("left.yaml", ros_camera("left", 64, 0.0));
  std::string text = ros_camera("right", 64, -3300.0);
  text.replace(text.find("data: [55"), 9, "data: [0.");
  const std::string flat = write_file("flat.yaml", text);
  EXPECT_EQ(read_error(left + "," + flat), flat + ": field projection_matrix: focal lengths must be positive");
  text = ros_camera("right", 64, -3300.0);
  text.replace(text.find("data: [1, 0, 0"), 14, "data: [2, 0, 0");
  const std::string stretched = write_file("stretched.yaml", text);
  EXPECT_EQ(read_error(left + "," + stretched),
            stretched + ": field rectification_matrix: not a rotation (R R^T is not I)");
  auto fields = opencv_fields();
  fields["R"] = opencv_matrix(3, 3, "-1., 0., 0., 0., 1., 0., 0., 0., 1.");
  EXPECT_NE(read_error(opencv_file(fields)).find("field R: not a rotation (a reflection"), std::string::npos);
}

// Where a point of the left camera's frame (mm) lands in each rectified image.
struct RectifiedPair {
  sh::PixelPoint left, right;
};

RectifiedPair project_rectified(const sh::StereoCalibration& c, const double X[3]) {
  const auto rotate = [](const std::array<double, 9>& R, const double* p, double* out) {
    for (int r = 0; r < 3; ++r) out[r] = R[3 * r] * p[0] + R[3 * r + 1] * p[1] + R[3 * r + 2] * p[2];
  };
  const auto project = [](const std::array<double, 12>& P, const double* p) {
    const double w = P[8] * p[0] + P[9] * p[1] + P[10] * p[2] + P[11];
    return sh::PixelPoint{(P[0] * p[0] + P[1] * p[1] + P[2] * p[2] + P[3]) / w,
                          (P[4] * p[0] + P[5] * p[1] + P[6] * p[2] + P[7]) / w};
  };
  double left[3], right_camera[3], right[3];
  rotate(c.R1, X, left);
  rotate(c.R, X, right_camera);
  for (int r = 0; r < 3; ++r) right_camera[r] += c.T[r];
  rotate(c.R2, right_camera, right);
  // P2 carries the baseline for points in the left rectified frame.
  return {project(c.P1, left), project(c.P2, left)};
}

TEST(Rectification, BouguetPutsEveryPointOnOneRow) {
  sh::StereoCalibration c = sh::read_calibration(opencv_file(opencv_fields()));
  sh::stereo_rectify(c);
  ASSERT_TRUE(c.rectified);
  const double baseline = -c.P2[3] / c.P2[0];
  EXPECT_NEAR(baseline, std::sqrt(60.0 * 60.0 + 0.25 + 1.0), 1e-9);
  for (const double z : {300.0, 1000.0, 5000.0}) {
    const double X[3] = {40.0, -25.0, z};
    const RectifiedPair p = project_rectified(c, X);
    EXPECT_NEAR(p.left.y, p.right.y, 1e-9);
    // The rectified right camera sees the point through R2 (R X + T) with P1: the same.
    double camera[3], rectified[3];
    for (int r = 0; r < 3; ++r) camera[r] = c.R[3 * r] * X[0] + c.R[3 * r + 1] * X[1] + c.R[3 * r + 2] * X[2] + c.T[r];
    for (int r = 0; r < 3; ++r)
      rectified[r] = c.R2[3 * r] * camera[0] + c.R2[3 * r + 1] * camera[1] + c.R2[3 * r + 2] * camera[2];
    EXPECT_NEAR(c.P1[0] * rectified[0] / rectified[2] + c.P1[2], p.right.x, 1e-6);
    EXPECT_NEAR(c.P1[5] * rectified[1] / rectified[2] + c.P1[6], p.right.y, 1e-6);
  }
}

TEST(Rectification, UndistortInvertsDistort) {
  const sh::StereoCalibration c = sh::read_calibration(opencv_file(opencv_fields()));
  for (const auto& camera : {c.left, c.right}) {
    const sh::PixelPoint raw = sh::distort(camera, 0.3, -0.2);
    const sh::PixelPoint n = sh::undistort_to_normalised(camera, raw.x, raw.y);
    EXPECT_NEAR(n.x, 0.3, 1e-4);
    EXPECT_NEAR(n.y, -0.2, 1e-4);
  }
}

TEST(Rectification, RejectsVerticalAndSwappedRigs) {
  auto fields = opencv_fields();
  fields["T"] = opencv_matrix(3, 1, "60., 0.5, 1.");
  sh::StereoCalibration c = sh::read_calibration(opencv_file(fields));
  EXPECT_THROW(sh::stereo_rectify(c), sh::Error);
  fields["T"] = opencv_matrix(3, 1, "1., -60., 1.");
  c = sh::read_calibration(opencv_file(fields));
  EXPECT_THROW(sh::stereo_rectify(c), sh::Error);
}

// A rig without distortion or rotation whose principal point is the image centre:
// rectification is the identity.
std::map<std::string, std::string> ideal_fields() {
  auto fields = opencv_fields();
  fields["K1"] = fields["K2"] = opencv_matrix(3, 3, "60., 0., 31.5, 0., 60., 23.5, 0., 0., 1.");
  fields["D1"] = fields["D2"] = opencv_matrix(1, 5, "0., 0., 0., 0., 0.");
  fields["R"] = opencv_matrix(3, 3, "1., 0., 0., 0., 1., 0., 0., 0., 1.");
  fields["T"] = opencv_matrix(3, 1, "-60., 0., 0.");
  return fields;
}

sh::ImageU8 random_image(int width, int height, int channels) {
  sh::ImageU8 image(width, height, channels);
  unsigned state = 7;
  for (auto& p : image.pixels) p = static_cast<uint8_t>((state = state * 1103515245u + 12345u) >> 16);
  return image;
}

TEST(Rectifier, IdealRigIsTheIdentity) {
  const sh::Rectifier rectifier(sh::read_calibration(opencv_file(ideal_fields())), 64, 48);
  EXPECT_FLOAT_EQ(rectifier.rig().baseline_mm, 60.0f);
  EXPECT_FLOAT_EQ(rectifier.rig().cx, 31.5f);
  for (const int channels : {1, 3}) {
    const sh::ImageU8 a = random_image(64, 48, channels), b = random_image(64, 48, channels);
    sh::ImageU8 left, right;
    rectifier.rectify(a, b, left, right);
    EXPECT_EQ(left.pixels, a.pixels) << channels << " channels";
    EXPECT_EQ(right.pixels, b.pixels) << channels << " channels";
  }
}

TEST(Rectifier, ShiftedProjectionBlendsAndBlacksOutTheOutside) {
  auto fields = ideal_fields();
  // The rectified principal point 10.5 px right of the raw one: output x reads raw x - 10.5.
  const std::string P1 = "60., 0., 42., 0., 0., 60., 23.5, 0., 0., 0., 1., 0.";
  fields["R1"] = fields["R2"] = opencv_matrix(3, 3, "1., 0., 0., 0., 1., 0., 0., 0., 1.");
  fields["P1"] = opencv_matrix(3, 4, P1);
  fields["P2"] = opencv_matrix(3, 4, "60., 0., 42., -3600., 0., 60., 23.5, 0., 0., 0., 1., 0.");
  const sh::Rectifier rectifier(sh::read_calibration(opencv_file(fields)), 64, 48);
  const sh::ImageU8 raw = random_image(64, 48, 3);
  sh::ImageU8 left, right;
  rectifier.rectify(raw, raw, left, right);
  for (int y = 0; y < 48; ++y)
    for (int c = 0; c < 3; ++c) {
      for (int x = 0; x < 10; ++x) EXPECT_EQ(left.at(x, y, c), 0) << x << "," << y;
      EXPECT_EQ(left.at(10, y, c), (raw.at(0, y, c) * 16 + 16) >> 5);  // half black, half raw column 0
      for (int x = 11; x < 64; ++x)
        EXPECT_EQ(left.at(x, y, c), (raw.at(x - 11, y, c) * 16 + raw.at(x - 10, y, c) * 16 + 16) >> 5);
    }
  EXPECT_EQ(left.pixels, right.pixels);
}

}  // namespace

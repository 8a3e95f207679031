#include "lab/chessboard.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

namespace sh::lab {

namespace {

namespace fs = std::filesystem;

std::vector<ImagePair> folder_pairs(const fs::path& dir) {
  std::map<std::string, ImagePair> by_suffix;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("left", 0) == 0) by_suffix[name.substr(4)].left = entry.path().string();
    if (name.rfind("right", 0) == 0) by_suffix[name.substr(5)].right = entry.path().string();
  }
  std::vector<ImagePair> pairs;
  for (const auto& [suffix, pair] : by_suffix)
    if (!pair.left.empty() && !pair.right.empty()) pairs.push_back(pair);
  if (pairs.empty()) throw Error(dir.string() + ": no left*/right* image pairs");
  return pairs;
}

cv::Mat read_image(const std::string& path, int flags) {
  cv::Mat image = cv::imread(path, flags);
  if (image.empty()) throw Error(path + ": cannot read the image");
  return image;
}

// The board's inner corners refined to a tenth of a pixel or so; empty if not found.
std::vector<cv::Point2f> find_corners(const cv::Mat& grey, cv::Size board) {
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(grey, board, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return {};
  cv::cornerSubPix(grey, corners, {11, 11}, {-1, -1},
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
  return corners;
}

std::vector<cv::Point3f> board_points(cv::Size board, double square_mm) {
  std::vector<cv::Point3f> points;
  for (int y = 0; y < board.height; ++y)
    for (int x = 0; x < board.width; ++x)
      points.emplace_back(static_cast<float>(x * square_mm), static_cast<float>(y * square_mm), 0.0f);
  return points;
}

cv::Mat bgr_image(const ImageU8& rgb) {
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(rgb.height, rgb.width, CV_8UC3, const_cast<uint8_t*>(rgb.pixels.data())), bgr,
               cv::COLOR_RGB2BGR);
  return bgr;
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto index = static_cast<std::size_t>(p * static_cast<double>(values.size() - 1) + 0.5);
  return values[std::min(index, values.size() - 1)];
}

cv::Mat mat_of(const double* data, int rows, int cols) {
  return cv::Mat(rows, cols, CV_64F, const_cast<double*>(data)).clone();
}

// Values of ours within 1 grey level of OpenCV's initUndistortRectifyMap + remap of
// the same calibration, counted into `close` of `total`.
void compare_with_opencv(const cv::Mat& raw_bgr, const ImageU8& ours, const CameraIntrinsics& camera,
                         const std::array<double, 9>& R, const std::array<double, 12>& P, long& close, long& total) {
  cv::Mat map_x, map_y, theirs;
  cv::initUndistortRectifyMap(mat_of(camera.K.data(), 3, 3), mat_of(camera.distortion.data(), 1, 8),
                              mat_of(R.data(), 3, 3), mat_of(P.data(), 3, 4), {ours.width, ours.height}, CV_32FC1,
                              map_x, map_y);
  cv::remap(raw_bgr, theirs, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  const cv::Mat mine = bgr_image(ours);
  cv::Mat difference;
  cv::absdiff(mine, theirs, difference);
  close += cv::countNonZero(difference.reshape(1) <= 1);
  total += static_cast<long>(difference.total() * difference.channels());
}

}  // namespace

std::vector<ImagePair> chessboard_pairs(const std::vector<std::string>& inputs) {
  if (inputs.size() == 1 && fs::is_directory(inputs[0])) return folder_pairs(inputs[0]);
  if (inputs.size() < 2 || inputs.size() % 2 != 0)
    throw Error("calibrate: give a folder of left*/right* images or the images as left right left right ...");
  std::vector<ImagePair> pairs;
  for (std::size_t i = 0; i < inputs.size(); i += 2) pairs.push_back({inputs[i], inputs[i + 1]});
  return pairs;
}

ChessboardCalibration calibrate_chessboard(const std::vector<ImagePair>& pairs, cv::Size board, double square_mm) {
  ChessboardCalibration c;
  std::vector<std::vector<cv::Point2f>> left_points, right_points;
  for (const ImagePair& pair : pairs) {
    const cv::Mat left = read_image(pair.left, cv::IMREAD_GRAYSCALE),
                  right = read_image(pair.right, cv::IMREAD_GRAYSCALE);
    if (c.image_size.empty()) c.image_size = left.size();
    if (left.size() != c.image_size || right.size() != c.image_size)
      throw Error(pair.left + ", " + pair.right + ": not the size of the first pair");
    auto left_corners = find_corners(left, board), right_corners = find_corners(right, board);
    if (left_corners.empty() || right_corners.empty()) {
      c.skipped.push_back(pair.left);
      continue;
    }
    left_points.push_back(std::move(left_corners));
    right_points.push_back(std::move(right_corners));
  }
  c.pairs_used = static_cast<int>(left_points.size());
  if (c.pairs_used < 3)
    throw Error("calibrate: the board was found in " + std::to_string(c.pairs_used) + " pairs; need 3");
  const std::vector<std::vector<cv::Point3f>> object_points(left_points.size(), board_points(board, square_mm));
  c.K1 = cv::initCameraMatrix2D(object_points, left_points, c.image_size, 0);
  c.K2 = cv::initCameraMatrix2D(object_points, right_points, c.image_size, 0);
  cv::Mat E, F;
  c.rms = cv::stereoCalibrate(object_points, left_points, right_points, c.K1, c.D1, c.K2, c.D2, c.image_size, c.R, c.T,
                              E, F,
                              cv::CALIB_FIX_ASPECT_RATIO | cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_USE_INTRINSIC_GUESS |
                                  cv::CALIB_SAME_FOCAL_LENGTH | cv::CALIB_RATIONAL_MODEL | cv::CALIB_FIX_K3 |
                                  cv::CALIB_FIX_K4 | cv::CALIB_FIX_K5,
                              cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
  cv::Mat Q;
  cv::stereoRectify(c.K1, c.D1, c.K2, c.D2, c.image_size, c.R, c.T, c.R1, c.R2, c.P1, c.P2, Q, cv::CALIB_ZERO_DISPARITY,
                    -1, c.image_size);
  return c;
}

void write_calibration(const std::string& path, const ChessboardCalibration& c) {
  cv::FileStorage out(path, cv::FileStorage::WRITE);
  if (!out.isOpened()) throw Error(path + ": cannot write the calibration");
  out << "image_size" << c.image_size << "K1" << c.K1 << "D1" << c.D1 << "K2" << c.K2 << "D2" << c.D2 << "R" << c.R
      << "T" << c.T << "R1" << c.R1 << "R2" << c.R2 << "P1" << c.P1 << "P2" << c.P2 << "rms" << c.rms;
}

ImageU8 rgb_image(const cv::Mat& bgr) {
  ImageU8 rgb(bgr.cols, bgr.rows, 3);
  cv::cvtColor(bgr, cv::Mat(rgb.height, rgb.width, CV_8UC3, rgb.pixels.data()), cv::COLOR_BGR2RGB);
  return rgb;
}

RectificationCheck check_rectification(const std::vector<ImagePair>& pairs, const Rectifier& rectifier,
                                       cv::Size board) {
  RectificationCheck check;
  const StereoCalibration& c = rectifier.calibration();
  long close = 0, total = 0;
  ImageU8 left, right;
  for (const ImagePair& pair : pairs) {
    const cv::Mat left_bgr = read_image(pair.left, cv::IMREAD_COLOR),
                  right_bgr = read_image(pair.right, cv::IMREAD_COLOR);
    rectifier.rectify(rgb_image(left_bgr), rgb_image(right_bgr), left, right);
    compare_with_opencv(left_bgr, left, c.left, c.R1, c.P1, close, total);
    compare_with_opencv(right_bgr, right, c.right, c.R2, c.P2, close, total);
    cv::Mat left_grey, right_grey;
    cv::cvtColor(bgr_image(left), left_grey, cv::COLOR_BGR2GRAY);
    cv::cvtColor(bgr_image(right), right_grey, cv::COLOR_BGR2GRAY);
    const auto left_corners = find_corners(left_grey, board), right_corners = find_corners(right_grey, board);
    if (left_corners.empty() || right_corners.empty()) continue;
    ++check.pairs;
    for (std::size_t i = 0; i < left_corners.size(); ++i)
      check.row_differences.push_back(std::abs(static_cast<double>(left_corners[i].y - right_corners[i].y)));
  }
  const auto& d = check.row_differences;
  if (!d.empty()) {
    for (const double v : d) check.mean += v / static_cast<double>(d.size());
    check.p99 = percentile(d, 0.99);
    check.max = *std::max_element(d.begin(), d.end());
  }
  check.remap_agreement = total > 0 ? static_cast<double>(close) / static_cast<double>(total) : 0.0;
  return check;
}

}  // namespace sh::lab

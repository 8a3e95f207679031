#pragma once
// Stereo calibration from chessboard pairs with OpenCV (host tools and tests only), and
// the check of a rectification by the rows of the corners it gives.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "image/image.hpp"
#include "rectify/rectifier.hpp"

namespace sh::lab {

struct ImagePair {
  std::string left, right;
};

// One folder's left*/right* pairs (matched by what follows "left"/"right"), or a list of
// files taken as left, right, left, right, ...
std::vector<ImagePair> chessboard_pairs(const std::vector<std::string>& inputs);

struct ChessboardCalibration {
  cv::Size image_size;
  cv::Mat K1, D1, K2, D2, R, T, R1, R2, P1, P2;
  double rms = 0.0;  // stereoCalibrate's reprojection error (px)
  int pairs_used = 0;
  std::vector<std::string> skipped;  // pairs where a board was not found in both views
};

// stereoCalibrate (rational model, as OpenCV's stereo_calib sample) and stereoRectify
// (CALIB_ZERO_DISPARITY, alpha = -1) on the inner corners of a board of `board` corners
// with squares of `square_mm`.
ChessboardCalibration calibrate_chessboard(const std::vector<ImagePair>& pairs, cv::Size board, double square_mm);

// In OpenCV's FileStorage YAML: image_size, K1, D1, K2, D2, R, T, R1, R2, P1, P2, rms.
void write_calibration(const std::string& path, const ChessboardCalibration& calibration);

// Our rectification of the pairs checked against the rows of the corners found in it,
// and our remap against OpenCV's of the same calibration.
struct RectificationCheck {
  int pairs = 0;                        // pairs with the board found in both rectified views
  std::vector<double> row_differences;  // |y_left - y_right| per corner (px)
  double mean = 0.0, p99 = 0.0, max = 0.0;
  double remap_agreement = 0.0;  // fraction of values within 1 grey level of cv::remap
};

RectificationCheck check_rectification(const std::vector<ImagePair>& pairs, const Rectifier& rectifier, cv::Size board);

ImageU8 rgb_image(const cv::Mat& bgr);

}  // namespace sh::lab

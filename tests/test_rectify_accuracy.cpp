// OpenCV's chessboard samples (9x6 inner corners): calibrated by stereohand-lab's code,
// written to a file, read back by our reader and rectified by our remap kernel. Reference
// (OpenCV's stereoCalibrate + stereoRectify, rational model): RMS 0.63 px, corner row
// difference 0.19 px mean, 0.88 px p99.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "lab/chessboard.hpp"
#include "rectify/calibration.hpp"
#include "rectify/rectification.hpp"

namespace {

namespace fs = std::filesystem;

TEST(RectifyAccuracy, ChessboardRowsAgreeAfterOurRemap) {
  const fs::path data = fs::path(STEREOHAND_DATA_DIR) / "calib-chessboard";
  if (!fs::exists(data)) GTEST_SKIP() << data << " not found";
  const cv::Size board(9, 6);
  const auto pairs = sh::lab::chessboard_pairs({data.string()});
  const auto calibration = sh::lab::calibrate_chessboard(pairs, board, 25.0);
  const std::string path = (fs::temp_directory_path() / "stereohand-test-chessboard.yml").string();
  sh::lab::write_calibration(path, calibration);
  const sh::StereoCalibration loaded = sh::read_calibration(path);
  const sh::Rectifier rectifier(loaded, loaded.width, loaded.height);
  const auto check = sh::lab::check_rectification(pairs, rectifier, board);
  std::printf(
      "%d pairs, RMS %.3f px; rows after our remap (%d pairs): mean %.3f, p99 %.3f, max %.3f px; "
      "within 1 grey level of cv::remap: %.3f %%\n",
      calibration.pairs_used, calibration.rms, check.pairs, check.mean, check.p99, check.max,
      100.0 * check.remap_agreement);
  EXPECT_LT(calibration.rms, 1.0);
  EXPECT_GE(check.pairs, 10);
  EXPECT_LT(check.mean, 0.3);
  EXPECT_LT(check.p99, 1.0);
  EXPECT_GE(check.remap_agreement, 0.99);

  // Our Bouguet rectification of the same R, T against the file's (OpenCV's).
  sh::StereoCalibration ours = loaded;
  ours.rectified = false;
  sh::stereo_rectify(ours);
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(ours.R1[i], loaded.R1[i], 1e-9) << "R1 " << i;
    EXPECT_NEAR(ours.R2[i], loaded.R2[i], 1e-9) << "R2 " << i;
  }
  for (int i = 0; i < 12; ++i) {
    EXPECT_NEAR(ours.P1[i], loaded.P1[i], 1e-3) << "P1 " << i;
    EXPECT_NEAR(ours.P2[i], loaded.P2[i], 1e-6 * std::abs(loaded.P2[i]) + 1e-3) << "P2 " << i;
  }
}

}  // namespace

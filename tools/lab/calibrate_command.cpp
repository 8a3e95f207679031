// stereohand-lab calibrate: chessboard pairs in, an OpenCV FileStorage calibration out,
// and our rectification of the pairs checked by the rows of their corners.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "lab/chessboard.hpp"
#include "lab/commands.hpp"
#include "rectify/calibration.hpp"

namespace sh::lab {

namespace {

struct CalibrateOptions {
  std::vector<std::string> inputs;
  std::string board = "9x6";
  double square_mm = 25.0;
  std::string out = "calibration.yml";
};

cv::Size board_size(const std::string& text) {
  int columns = 0, rows = 0;
  char x = 0;
  if (std::sscanf(text.c_str(), "%d%c%d", &columns, &x, &rows) != 3 || x != 'x' || columns < 2 || rows < 2)
    throw Error("--board expects the inner corners as COLUMNSxROWS, e.g. 9x6; got '" + text + "'");
  return {columns, rows};
}

void run_calibrate(const CalibrateOptions& o) {
  const cv::Size board = board_size(o.board);
  const std::vector<ImagePair> pairs = chessboard_pairs(o.inputs);
  const ChessboardCalibration calibration = calibrate_chessboard(pairs, board, o.square_mm);
  for (const std::string& skipped : calibration.skipped) std::printf("no board in both views: %s\n", skipped.c_str());
  write_calibration(o.out, calibration);
  std::printf("%d of %zu pairs, %dx%d, RMS reprojection error %.3f px: %s\n", calibration.pairs_used, pairs.size(),
              calibration.image_size.width, calibration.image_size.height, calibration.rms, o.out.c_str());
  // The file as the product reads it, through our remap.
  const StereoCalibration loaded = read_calibration(o.out);
  const Rectifier rectifier(loaded, loaded.width, loaded.height);
  const StereoRig& rig = rectifier.rig();
  std::printf("rectified: fx %.2f, fy %.2f, cx %.2f, cy %.2f, baseline %.2f mm\n", static_cast<double>(rig.fx),
              static_cast<double>(rig.fy), static_cast<double>(rig.cx), static_cast<double>(rig.cy),
              static_cast<double>(rig.baseline_mm));
  const RectificationCheck check = check_rectification(pairs, rectifier, board);
  std::printf("row difference of the corners after our remap (%d pairs): mean %.3f px, p99 %.3f px, max %.3f px\n",
              check.pairs, check.mean, check.p99, check.max);
  std::printf("our remap within 1 grey level of cv::remap: %.3f %%\n", 100.0 * check.remap_agreement);
}

}  // namespace

void add_calibrate(CLI::App& app) {
  auto* cmd = app.add_subcommand("calibrate", "Stereo calibration from chessboard pairs (OpenCV) to a YAML file");
  auto o = std::make_shared<CalibrateOptions>();
  cmd->add_option("INPUTS", o->inputs, "A folder of left*/right* images, or images as left right left right ...")
      ->required();
  cmd->add_option("--board", o->board, "Inner corners, COLUMNSxROWS")->capture_default_str();
  cmd->add_option("--square-mm", o->square_mm, "Side of a square (mm): the unit of T")->capture_default_str();
  cmd->add_option("--out", o->out, "The calibration file (OpenCV FileStorage YAML)")->capture_default_str();
  cmd->callback([o] { run_calibrate(*o); });
}

}  // namespace sh::lab

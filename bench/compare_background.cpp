// Host-side peer comparison: foreground agreement (F1 against the GT hand masks) of our
// adaptive GMM background subtraction and OpenCV's BackgroundSubtractorMOG2 on the same
// training sequences. Usage: compare_background ROOT/images/<B>Training [...]
#include <opencv2/video/background_segm.hpp>

#include <cstdio>
#include <exception>

#include "input/stb.hpp"
#include "skin/background_gmm.hpp"

namespace {

struct F1 {
  long tp = 0, fp = 0, fn = 0;
  void add(const std::uint8_t* mask, const sh::ImageU8& truth) {
    for (std::size_t i = 0; i < truth.pixels.size(); ++i) {
      const bool m = mask[i] != 0, t = truth.pixels[i] != 0;
      tp += m && t;
      fp += m && !t;
      fn += !m && t;
    }
  }
  double value() const { return tp ? 2.0 * tp / (2.0 * tp + fp + fn) : 0.0; }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s ROOT/images/<B>Training [...]\n", argv[0]);
    return 2;
  }
  try {
    for (int a = 1; a < argc; ++a) {
      sh::StbReplay replay(argv[a]);
      sh::BackgroundGmm ours(replay.width(), replay.height());
      // OpenCV's defaults (history 500, varThreshold 16), shadows off: ours has none.
      cv::Ptr<cv::BackgroundSubtractorMOG2> mog2 = cv::createBackgroundSubtractorMOG2(500, 16, false);
      sh::ImageU8 fg(replay.width(), replay.height());
      cv::Mat cv_fg;
      F1 f_ours, f_mog2;
      int n = 0;
      while (const sh::StereoFrame* f = replay.next()) {
        ours.apply(f->left, fg);
        // OpenCV wants BGR; the colour order does not matter to either model.
        const cv::Mat frame(f->left.height, f->left.width, CV_8UC3, const_cast<std::uint8_t*>(f->left.pixels.data()));
        mog2->apply(frame, cv_fg);
        if (n++ == 0 || !f->has_mask) continue;  // the first frame is all new to both
        f_ours.add(fg.pixels.data(), f->mask);
        f_mog2.add(cv_fg.ptr<std::uint8_t>(), f->mask);
      }
      std::printf("%s: %d frames  ours F1 %.3f  OpenCV MOG2 F1 %.3f\n", argv[a], n, f_ours.value(), f_mog2.value());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "compare_background: %s\n", e.what());
    return 1;
  }
  return 0;
}

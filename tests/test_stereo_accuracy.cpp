// Quality on real data in ../shared/data: Middlebury v2 bad-pixel rates and the real
// STB frame's palm disparity.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "eval/middlebury.hpp"
#include "image/png_io.hpp"
#include "stereo/stereo.hpp"

namespace {

const std::string kData = STEREOHAND_DATA_DIR;

struct SceneBar {
  const char* name;
  int num_disparities;
  double max_nonocc;  // percent
  int subsample;      // 2: the default fast guided filter; 1: the exact one
};

class Middlebury : public ::testing::TestWithParam<SceneBar> {};

TEST_P(Middlebury, NonoccludedBadPixelsUnderTheBar) {
  const auto [name, num, bar, subsample] = GetParam();
  const sh::MiddleburyScene scene = sh::load_middlebury(kData + "/middlebury/" + name);
  sh::StereoConfig c;  // the defaults, plus the median refinement eval-stereo uses
  c.median_radius = 5;
  if (subsample == 1) {  // the exact filter's own tuning
    c.subsample = 1;
    c.radius = 9;
    c.eps = 0.0003f;
  }
  c.width = scene.left.width;
  c.height = scene.left.height;
  c.num_disparities = num;
  c.threads = 2;
  sh::TraditionalStereo stereo(c);
  const auto rates = sh::bad_pixel_rates(stereo.compute(scene.left, scene.right).disparity, scene);
  RecordProperty("nonocc", std::to_string(rates.nonocc));
  EXPECT_LT(rates.nonocc, bar);
  EXPECT_LE(rates.nonocc, rates.all);  // occluded pixels are the harder ones
}

INSTANTIATE_TEST_SUITE_P(Scenes, Middlebury,
                         ::testing::Values(SceneBar{"tsukuba", 16, 5.0, 2}, SceneBar{"venus", 32, 1.5, 2},
                                           SceneBar{"teddy", 64, 9.0, 2}, SceneBar{"tsukuba", 16, 5.0, 1},
                                           SceneBar{"venus", 32, 1.5, 1}, SceneBar{"teddy", 64, 9.0, 1}),
                         [](const auto& p) {
                           return std::string(p.param.name) + (p.param.subsample == 1 ? "_exact" : "_fast");
                         });

// B1Counting frame 0's palm centre from its label, in the Bumblebee2 left camera
// (docs/DATA.md).
TEST(StbFrame, PalmDisparityMatchesTheLabel) {
  const std::string dir = kData + "/stb/images/B1Counting/";
  const sh::ImageU8 left = sh::read_png_rgb(dir + "BB_left_0.png");
  const sh::ImageU8 right = sh::read_png_rgb(dir + "BB_right_0.png");
  sh::StereoConfig c;
  c.width = left.width;
  c.height = left.height;
  c.min_disparity = 64;
  c.num_disparities = 192;
  c.threads = 2;
  sh::TraditionalStereo stereo(c);
  const auto& d = stereo.compute(left, right).disparity;
  const double fx = 822.79041, cx = 318.47345, cy = 250.31296;
  const double X = 126.5, Y = 56.8, Z = 664.4;
  const int u = static_cast<int>(std::lround(fx * X / Z + cx));
  const int v = static_cast<int>(std::lround(fx * Y / Z + cy));
  std::vector<float> window;
  for (int y = v - 7; y <= v + 7; ++y)
    for (int x = u - 7; x <= u + 7; ++x) window.push_back(d.at(x, y));
  std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
  const float median = window[window.size() / 2];
  RecordProperty("palm_disparity", std::to_string(median));
  EXPECT_GE(median, 146.0f);
  EXPECT_LE(median, 156.0f);
}

}  // namespace

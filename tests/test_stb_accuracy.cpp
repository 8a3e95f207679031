// The real STB frame in ../shared/data/stb (B1Counting: frame 0 images, all 1500 labels):
// its labels and images as the replay reads them, and the hand the generic skin model and
// the constrained stereo find on it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "expect_error.hpp"
#include "input/stb.hpp"
#include "segment/hand_segmenter.hpp"
#include "skin/skin_model.hpp"
#include "stereo/constrained_stereo.hpp"

namespace {

const std::string kStb = std::string(STEREOHAND_DATA_DIR) + "/stb";

TEST(StbLabels, LoadAs21JointsBy1500FramesAndMatchFrameZero) {
  const auto labels = sh::load_stb_labels(kStb + "/labels/B1Counting_BB.mat");
  ASSERT_EQ(labels.size(), 1500u);
  // docs/DATA.md: frame 0's palm centre at about (126.5, 56.8, 664.4) mm.
  EXPECT_NEAR(labels[0][0][0], 126.5f, 0.1f);
  EXPECT_NEAR(labels[0][0][1], 56.8f, 0.1f);
  EXPECT_NEAR(labels[0][0][2], 664.4f, 0.1f);
  // A hand: every joint within 25 cm of the palm, in front of the camera.
  for (const auto& joint : labels[0]) {
    const float d = std::hypot(joint[0] - labels[0][0][0], joint[1] - labels[0][0][1], joint[2] - labels[0][0][2]);
    EXPECT_LT(d, 250.0f);
    EXPECT_GT(joint[2], 200.0f);
  }
}

TEST(StbReplay, ReadsTheFirstPairWithItsLabel) {
  sh::StbReplay replay(kStb + "/images/B1Counting/");
  EXPECT_EQ(replay.width(), 640);
  EXPECT_EQ(replay.height(), 480);
  EXPECT_EQ(replay.frames(), 1500);
  const sh::StereoFrame* f = replay.next();
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->index, 0);
  EXPECT_EQ(f->left.width, 640);
  EXPECT_EQ(f->right.channels, 3);
  EXPECT_TRUE(f->has_joints);
  EXPECT_NEAR(f->joints[0][2], 664.4f, 0.1f);
  EXPECT_FALSE(f->has_depth);
  // Only frame 0's images ship: frame 1 is missing, and says so.
  expect_error([&] { replay.next(); }, "STB frame 1 is missing");
}

float distance_to_bone(float x, float y, const float* a, const float* b) {
  const float vx = b[0] - a[0], vy = b[1] - a[1];
  const float t = std::clamp(((x - a[0]) * vx + (y - a[1]) * vy) / (vx * vx + vy * vy + 1e-6f), 0.0f, 1.0f);
  return std::hypot(x - (a[0] + t * vx), y - (a[1] + t * vy));
}

// Segmentation on real data: on STB B1Counting frame 0, the generic skin model and the
// constrained stereo's depth give a hand region that holds at least 19 of the 21
// projected label joints, with at least 80 % of its pixels within 25 px of the skeleton
// (the face, skin at another depth, stays out).
TEST(StbSegmentation, GenericModelFindsTheLabelledHandNotTheFace) {
  sh::StbReplay replay(kStb + "/images/B1Counting");
  const sh::StereoFrame* f = replay.next();
  const sh::StereoRig& rig = replay.rig();
  sh::StereoConfig c;
  c.width = 640;
  c.height = 480;
  c.min_disparity = 96;
  c.num_disparities = 256;
  c.threads = 2;
  sh::ImageU8 skin(640, 480);
  sh::SkinModel::generic().lookup(f->left, skin);
  sh::ConstrainedStereo stereo(c);
  sh::HandSegmenter segmenter(640, 480, rig.fx * rig.baseline_mm);
  const sh::ImageU8& mask = segmenter.segment(skin, stereo.compute(f->left, f->right, skin), &stereo.unsupported());
  ASSERT_TRUE(segmenter.found());
  float uv[21][2];
  int inside = 0;
  for (int j = 0; j < 21; ++j) {
    const auto& p = f->joints[j];
    uv[j][0] = rig.fx * p[0] / p[2] + rig.cx;
    uv[j][1] = rig.fy * p[1] / p[2] + rig.cy;
    inside += mask.at(static_cast<int>(std::lround(uv[j][0])), static_cast<int>(std::lround(uv[j][1]))) != 0;
  }
  EXPECT_GE(inside, 19);
  long pixels = 0, near = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      if (!mask.at(x, y)) continue;
      float best = 1e9f;
      for (int finger = 0; finger < 5; ++finger)
        for (int k = 0; k < 4; ++k) {
          const int a = k == 0 ? 0 : 4 * finger + k, b = 4 * finger + k + 1;
          best = std::min(best, distance_to_bone(static_cast<float>(x), static_cast<float>(y), uv[a], uv[b]));
        }
      ++pixels;
      near += best <= 25;
    }
  std::printf("%d of 21 label joints inside; %.1f %% of %ld pixels within 25 px of the skeleton\n", inside,
              100.0 * static_cast<double>(near) / static_cast<double>(pixels), pixels);
  EXPECT_GE(near, 0.8 * pixels) << near << " of " << pixels;
  EXPECT_NEAR(segmenter.hand_depth_mm(), f->joints[0][2], 40.0f);
  // The face (left of the image) is no part of it.
  for (int y = 100; y < 360; ++y)
    for (int x = 0; x < 160; ++x) ASSERT_EQ(mask.at(x, y), 0) << x << "," << y;
}

}  // namespace

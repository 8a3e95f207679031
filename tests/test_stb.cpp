// STB layout replay on ../shared/data/stb (B1Counting: frame 0 images, all 1500 labels).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "expect_error.hpp"
#include "image/png_io.hpp"
#include "input/stb.hpp"
#include "synth/write_sequence.hpp"

namespace {

namespace fs = std::filesystem;
const std::string kStb = std::string(STEREOHAND_DATA_DIR) + "/stb";

TEST(StbLabels, LoadAs21JointsBy1500FramesAndMatchFrameZero) {
  const auto labels = sh::load_stb_labels(kStb + "/labels/B1Counting_BB.mat");
  ASSERT_EQ(labels.size(), 1500u);
  // FACTS.md: frame 0 palm centre at about (126.5, 56.8, 664.4) mm.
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

class StbBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs them in parallel.
    root_ = fs::temp_directory_path() /
            ("stereohand-stb-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "images" / "B9Test");
    fs::create_directories(root_ / "labels");
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

// A MATLAB v5 file holding one rows x cols double matrix of ones named `name`.
void write_ones(const std::string& path, const char* name, std::size_t rows, std::size_t cols) {
  sh::write_mat(path, {{name, {rows, cols}, std::vector<double>(rows * cols, 1.0)}});
}

TEST_F(StbBadInput, MatFileWithoutHandPara) {
  const std::string mat = (root_ / "labels" / "B9Test_BB.mat").string();
  write_ones(mat, "somethingElse", 1, 1);
  expect_error([&] { sh::load_stb_labels(mat); }, "no variable handPara");
}

TEST_F(StbBadInput, HandParaOfTheWrongShape) {
  const std::string mat = (root_ / "labels" / "B9Test_BB.mat").string();
  write_ones(mat, "handPara", 3, 20);
  expect_error([&] { sh::load_stb_labels(mat); }, "3 x 21 x N");
}

TEST_F(StbBadInput, NotAMatFileAndMissingLabels) {
  const std::string mat = (root_ / "labels" / "B9Test_BB.mat").string();
  std::ofstream(mat) << "this is not MATLAB";
  expect_error([&] { sh::load_stb_labels(mat); }, "B9Test_BB.mat");
  fs::remove(mat);
  expect_error([&] { sh::StbReplay replay((root_ / "images" / "B9Test").string()); }, "does not exist");
}

TEST_F(StbBadInput, TruncatedPng) {
  fs::copy_file(kStb + "/labels/B1Counting_BB.mat", root_ / "labels" / "B9Test_BB.mat");
  std::ifstream in(kStb + "/images/B1Counting/BB_left_0.png", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(root_ / "images" / "B9Test" / "BB_left_0.png", std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  expect_error([&] { sh::StbReplay replay((root_ / "images" / "B9Test").string()); }, "BB_left_0.png");
}

TEST_F(StbBadInput, DepthIsRedPlus256Green) {
  sh::ImageU8 rgb(2, 1, 3);
  rgb.pixels = {0x34, 0x02, 9, 0xff, 0x00, 0};  // 2 * 256 + 0x34, 0xff
  const std::string png = (root_ / "SK_depth_0.png").string();
  sh::write_png(png, rgb);
  const sh::ImageU16 d = sh::read_stb_depth(png);
  EXPECT_EQ(d.pixels[0], 2 * 256 + 0x34);
  EXPECT_EQ(d.pixels[1], 0xff);
}

}  // namespace

namespace {

// A synthetic sequence written in the STB layout reads back as the same frames.
TEST(SyntheticStb, WrittenSequenceReplaysAsTheLiveSource) {
  const fs::path root = fs::temp_directory_path() / "stereohand-synth-roundtrip";
  fs::remove_all(root);
  sh::synth::SynthOptions o;
  o.background = sh::synth::Background::b4;
  o.motion = sh::synth::Motion::random;
  o.frames = 3;
  o.rig.baseline_mm = 60;  // not STB's: read back from rig.txt
  sh::ThreadPool pool(2);
  int reported = 0;
  sh::synth::write_sequence(o, root.string(), pool, [&](int done) { reported = std::max(reported, done); });
  EXPECT_EQ(reported, 3);
  for (const char* f : {"BB_left_2.png", "BB_right_2.png", "SK_color_2.png", "SK_depth_2.png", "mask_2.png",
                        "BB_disp_2.png", "rig.txt"})
    EXPECT_TRUE(fs::is_regular_file(root / "images" / "B4Random" / f)) << f;
  EXPECT_TRUE(fs::is_regular_file(root / "labels" / "B4Random_SK.mat"));

  sh::StbReplay replay((root / "images" / "B4Random").string());
  EXPECT_EQ(replay.frames(), 3);
  EXPECT_FLOAT_EQ(replay.rig().baseline_mm, 60.0f);
  sh::synth::SynthSource live(o);
  for (int i = 0; i < 3; ++i) {
    const sh::StereoFrame* a = replay.next();
    const sh::StereoFrame* b = live.next();
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->left.pixels, b->left.pixels);
    EXPECT_EQ(a->right.pixels, b->right.pixels);
    EXPECT_EQ(a->depth_mm.pixels, b->depth_mm.pixels);
    EXPECT_EQ(a->mask.pixels, b->mask.pixels);
    ASSERT_TRUE(a->has_disparity && a->has_pose);
    for (std::size_t k = 0; k < a->disparity.pixels.size(); k += 97)
      EXPECT_NEAR(a->disparity.pixels[k], b->disparity.pixels[k], 0.5f / sh::kDisparityPngScale + 1e-3f);
    for (int j = 0; j < 21; ++j)
      for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(a->joints[j][c], b->joints[j][c]);
    for (int k = 0; k < 26; ++k) EXPECT_FLOAT_EQ(a->pose[k], b->pose[k]);
    EXPECT_FLOAT_EQ(a->hand_scale, b->hand_scale);
  }
  fs::remove_all(root);
}

TEST_F(StbBadInput, RigFileWithATypo) {
  fs::copy_file(kStb + "/labels/B1Counting_BB.mat", root_ / "labels" / "B9Test_BB.mat");
  fs::copy_file(kStb + "/images/B1Counting/BB_left_0.png", root_ / "images" / "B9Test" / "BB_left_0.png");
  std::ofstream(root_ / "images" / "B9Test" / "rig.txt") << sh::to_text(sh::StereoRig{}) << "basline_mm = 3\n";
  expect_error([&] { sh::StbReplay replay((root_ / "images" / "B9Test").string()); }, "unknown key 'basline_mm'");
  std::ofstream(root_ / "images" / "B9Test" / "rig.txt") << "width = 640\nfx = lots\n";
  expect_error([&] { sh::StbReplay replay((root_ / "images" / "B9Test").string()); }, "rig.txt:2");
}

}  // namespace

#include "segment/hand_segmenter.hpp"
#include "skin/skin_model.hpp"
#include "stereo/constrained_stereo.hpp"

namespace {

float distance_to_bone(float x, float y, const float* a, const float* b) {
  const float vx = b[0] - a[0], vy = b[1] - a[1];
  const float t = std::clamp(((x - a[0]) * vx + (y - a[1]) * vy) / (vx * vx + vy * vy + 1e-6f), 0.0f, 1.0f);
  return std::hypot(x - (a[0] + t * vx), y - (a[1] + t * vy));
}

// The real-data check: on STB B1Counting frame 0, the generic skin model and the
// constrained stereo's depth give a hand region that holds at least 19 of the 21
// projected label joints, with at least 80 % of its pixels within 25 px of the skeleton
// (the face, skin at another depth, stays out).
TEST(StbSegmentation, GenericModelFindsTheLabelledHandNotTheFace) {
  sh::StbReplay replay(kStb + "/images/B1Counting");
  const sh::StereoFrame* f = replay.next();
  const sh::StereoRig& rig = replay.rig();
  sh::StereoConfig c;
  c.width = 640, c.height = 480;
  c.min_disparity = 96, c.num_disparities = 256;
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
    uv[j][0] = rig.fx * p[0] / p[2] + rig.cx, uv[j][1] = rig.fy * p[1] / p[2] + rig.cy;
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
      ++pixels, near += best <= 25;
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

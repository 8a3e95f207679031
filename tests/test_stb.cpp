// The STB layout's reader and writer: bad files named in the error, the depth encoding,
// and a synthetic sequence written in the layout that replays as the live source. The
// bad files are made here or cut from ../shared/data/stb's B1Counting.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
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

// The fuzzer's finding: a size beyond an int was cast (undefined behaviour), not refused.
TEST(RigText, RefusesValuesItsFieldsCannotHold) {
  const std::string rig = sh::to_text(sh::StereoRig{});
  const auto with = [&](const std::string& line) { return [=] { sh::rig_from_text(rig + line, "rig.txt"); }; };
  expect_error(with("height = 5.4e47\n"), "'height' = 5.4e+47 is not a whole number of pixels");
  expect_error(with("width = 640.5\n"), "'width' = 640.5 is not a whole number of pixels");
  expect_error(with("fx = 1e300\n"), "'fx' = 1e+300 is out of range");
  EXPECT_EQ(sh::rig_from_text(rig + "width = 320\n", "rig.txt").width, 320);
}

}  // namespace

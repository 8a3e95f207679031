// STB layout replay on ../shared/data/stb (B1Counting: frame 0 images, all 1500 labels).
#include <gtest/gtest.h>
#include <matio.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "image/png_io.hpp"
#include "input/stb.hpp"

namespace {

namespace fs = std::filesystem;
const std::string kStb = std::string(STEREOHAND_DATA_DIR) + "/stb";

void expect_error(const auto& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one naming '" << needle << "'";
  } catch (const sh::Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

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
void write_mat(const std::string& path, const char* name, std::size_t rows, std::size_t cols) {
  mat_t* m = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  ASSERT_NE(m, nullptr);
  size_t dims[2] = {rows, cols};
  std::vector<double> values(rows * cols, 1.0);
  matvar_t* v = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, values.data(), 0);
  Mat_VarWrite(m, v, MAT_COMPRESSION_NONE);
  Mat_VarFree(v);
  Mat_Close(m);
}

TEST_F(StbBadInput, MatFileWithoutHandPara) {
  const std::string mat = (root_ / "labels" / "B9Test_BB.mat").string();
  write_mat(mat, "somethingElse", 1, 1);
  expect_error([&] { sh::load_stb_labels(mat); }, "no variable handPara");
}

TEST_F(StbBadInput, HandParaOfTheWrongShape) {
  const std::string mat = (root_ / "labels" / "B9Test_BB.mat").string();
  write_mat(mat, "handPara", 3, 20);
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

#pragma once
#include <string>
#include <vector>

#include "input/rig.hpp"
#include "input/stereo_source.hpp"

namespace sh {

// Stereo Hand Pose Tracking Benchmark (Zhang et al.) labels: `handPara`, 3 x 21 x N
// doubles in millimetres, from a MATLAB v5 file (read with libmatio).
std::vector<HandJoints> load_stb_labels(const std::string& mat_path);

// STB depth PNG (SK_depth_i.png): depth_mm = R + 256 G.
ImageU16 read_stb_depth(const std::string& png_path);
void write_stb_depth(const std::string& png_path, const ImageU16& depth_mm);

// A real double array for a MATLAB v5 file; values column-major.
struct MatArray {
  std::string name;
  std::vector<std::size_t> dims;
  std::vector<double> values;
};
void write_mat(const std::string& path, const std::vector<MatArray>& arrays);
void write_stb_labels(const std::string& mat_path, const std::vector<HandJoints>& labels);

// Synthetic sequences add, beside the STB files: mask_i.png (255 = hand),
// BB_disp_i.png (exact left disparity x 64, 16 bit), rig.txt, and
// labels/SEQ_pose.mat (`pose` 26 x N, `handScale`).
constexpr float kDisparityPngScale = 64.0f;

// Replays a sequence in the STB layout: ROOT/images/SEQ/BB_left_i.png, BB_right_i.png,
// optionally SK_depth_i.png and the synthetic extras below, and labels from ROOT/labels/SEQ_BB.mat. `sequence_dir` is
// ROOT/images/SEQ. Frames are timestamped at 30 fps from frame 0.
class StbReplay final : public StereoSource {
 public:
  explicit StbReplay(const std::string& sequence_dir);

  int width() const override { return width_; }
  int height() const override { return height_; }
  int frames() const { return static_cast<int>(labels_.size()); }
  const StereoRig& rig() const { return rig_; }  // rig.txt, else STB's Bumblebee2
  const std::vector<HandJoints>& labels() const { return labels_; }
  const StereoFrame* next() override;

 private:
  std::string dir_;
  std::vector<HandJoints> labels_;
  std::vector<std::array<float, 26>> poses_;
  std::vector<float> hand_scale_;
  StereoRig rig_;
  int width_ = 0, height_ = 0;
  int next_ = 0;
  StereoFrame frame_;
};

}  // namespace sh

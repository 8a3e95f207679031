#include "input/stb.hpp"

#include <matio.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "core/error.hpp"
#include "image/png_io.hpp"

namespace sh {
namespace {

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};

constexpr std::int64_t kFramePeriodNs = 1'000'000'000 / 30;

}  // namespace

std::vector<HandJoints> load_stb_labels(const std::string& mat_path) {
  if (!std::filesystem::is_regular_file(mat_path)) throw Error("label file '" + mat_path + "' does not exist");
  std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(mat_path.c_str(), MAT_ACC_RDONLY));
  if (!mat) throw Error("'" + mat_path + "' is not a readable MATLAB file");
  std::unique_ptr<matvar_t, VarFreer> var(Mat_VarRead(mat.get(), "handPara"));
  if (!var) throw Error("'" + mat_path + "' has no variable handPara");
  if (var->class_type != MAT_C_DOUBLE || var->rank != 3 || var->dims[0] != 3 || var->dims[1] != 21 || var->isComplex ||
      !var->data)
    throw Error("'" + mat_path + "': handPara must be a real 3 x 21 x N double array");
  const std::size_t frames = var->dims[2];
  const auto* data = static_cast<const double*>(var->data);
  std::vector<HandJoints> labels(frames);
  for (std::size_t n = 0; n < frames; ++n)  // column-major: (axis, joint, frame)
    for (std::size_t j = 0; j < 21; ++j)
      for (std::size_t a = 0; a < 3; ++a) labels[n][j][a] = static_cast<float>(data[a + 3 * (j + 21 * n)]);
  return labels;
}

ImageU16 read_stb_depth(const std::string& png_path) {
  const ImageU8 rgb = read_png_rgb(png_path);
  ImageU16 depth(rgb.width, rgb.height, 1);
  for (std::size_t i = 0; i < depth.pixels.size(); ++i)
    depth.pixels[i] = static_cast<std::uint16_t>(rgb.pixels[3 * i] + 256 * rgb.pixels[3 * i + 1]);
  return depth;
}

void write_stb_depth(const std::string& png_path, const ImageU16& depth) {
  ImageU8 rgb(depth.width, depth.height, 3);
  for (std::size_t i = 0; i < depth.pixels.size(); ++i) {
    rgb.pixels[3 * i] = static_cast<std::uint8_t>(depth.pixels[i] & 0xFF);
    rgb.pixels[3 * i + 1] = static_cast<std::uint8_t>(depth.pixels[i] >> 8);
  }
  write_png(png_path, rgb);
}

void write_mat(const std::string& path, const std::vector<MatArray>& arrays) {
  // A fixed header (matio's default holds the time): same data, same bytes.
  std::unique_ptr<mat_t, MatCloser> mat(
      Mat_CreateVer(path.c_str(), "MATLAB 5.0 MAT-file, written by stereohand", MAT_FT_MAT5));
  if (!mat) throw Error("cannot create MATLAB file '" + path + "'");
  for (const MatArray& a : arrays) {
    std::vector<std::size_t> dims = a.dims;
    std::vector<double> values = a.values;  // matio takes a non-const pointer
    std::unique_ptr<matvar_t, VarFreer> var(Mat_VarCreate(a.name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE,
                                                          static_cast<int>(dims.size()), dims.data(), values.data(),
                                                          MAT_F_DONT_COPY_DATA));
    if (!var || Mat_VarWrite(mat.get(), var.get(), MAT_COMPRESSION_NONE) != 0)
      throw Error("cannot write '" + a.name + "' to '" + path + "'");
  }
}

void write_stb_labels(const std::string& mat_path, const std::vector<HandJoints>& labels) {
  MatArray a{"handPara", {3, 21, labels.size()}, {}};
  a.values.reserve(labels.size() * 63);
  for (const HandJoints& frame : labels)
    for (const auto& joint : frame)
      for (float v : joint) a.values.push_back(v);
  write_mat(mat_path, {a});
}

namespace {

// labels/SEQ_pose.mat from the generator: `pose` 26 x N and `handScale` 1 x N.
void load_poses(const std::string& path, std::size_t frames, std::vector<std::array<float, 26>>& poses,
                std::vector<float>& scales) {
  std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat) throw Error("'" + path + "' is not a readable MATLAB file");
  std::unique_ptr<matvar_t, VarFreer> pose(Mat_VarRead(mat.get(), "pose"));
  std::unique_ptr<matvar_t, VarFreer> scale(Mat_VarRead(mat.get(), "handScale"));
  auto shaped = [&](const matvar_t* v, std::size_t rows) {
    return v && v->class_type == MAT_C_DOUBLE && v->rank == 2 && !v->isComplex && v->data && v->dims[0] == rows &&
           v->dims[1] == frames;
  };
  if (!shaped(pose.get(), 26) || !shaped(scale.get(), 1))
    throw Error("'" + path + "' must hold pose (26 x " + std::to_string(frames) + ") and handScale (1 x " +
                std::to_string(frames) + ")");
  const auto* p = static_cast<const double*>(pose->data);
  const auto* s = static_cast<const double*>(scale->data);
  poses.resize(frames);
  scales.resize(frames);
  for (std::size_t n = 0; n < frames; ++n) {
    for (std::size_t k = 0; k < 26; ++k) poses[n][k] = static_cast<float>(p[k + 26 * n]);
    scales[n] = static_cast<float>(s[n]);
  }
}

}  // namespace

StbReplay::StbReplay(const std::string& sequence_dir) : dir_(sequence_dir) {
  namespace fs = std::filesystem;
  fs::path dir = fs::path(sequence_dir).lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();  // a trailing slash
  if (!fs::is_directory(dir)) throw Error("STB sequence folder '" + sequence_dir + "' does not exist");
  const std::string seq = dir.filename().string();
  const fs::path root = dir.parent_path().parent_path();  // dir is ROOT/images/SEQ
  labels_ = load_stb_labels((root / "labels" / (seq + "_BB.mat")).string());
  if (labels_.empty()) throw Error("STB labels for '" + seq + "' hold no frames");
  const ImageU8 first = read_png_rgb((dir / "BB_left_0.png").string());
  width_ = first.width;
  height_ = first.height;
  const fs::path rig = dir / "rig.txt";
  if (fs::is_regular_file(rig)) {
    std::ifstream in(rig);
    std::stringstream text;
    text << in.rdbuf();
    rig_ = rig_from_text(text.str(), rig.string());
  }
  if (rig_.width != width_ || rig_.height != height_)
    throw Error("'" + dir.string() + "': the images are " + std::to_string(width_) + "x" + std::to_string(height_) +
                ", the rig is " + std::to_string(rig_.width) + "x" + std::to_string(rig_.height));
  const fs::path poses = root / "labels" / (seq + "_pose.mat");
  if (fs::is_regular_file(poses)) load_poses(poses.string(), labels_.size(), poses_, hand_scale_);
}

const StereoFrame* StbReplay::next() {
  if (next_ >= frames()) return nullptr;
  namespace fs = std::filesystem;
  const std::string i = std::to_string(next_);
  auto file = [&](const char* stem) { return (fs::path(dir_) / (stem + i + ".png")).string(); };
  const std::string left = file("BB_left_"), right = file("BB_right_");
  for (const std::string& f : {left, right})
    if (!fs::is_regular_file(f)) throw Error("STB frame " + i + " is missing: '" + f + "'");
  frame_.left = read_png_rgb(left);
  frame_.right = read_png_rgb(right);
  for (const ImageU8* im : {&frame_.left, &frame_.right})
    if (im->width != width_ || im->height != height_)
      throw Error("STB frame " + i + " is " + std::to_string(im->width) + "x" + std::to_string(im->height) +
                  ", the sequence is " + std::to_string(width_) + "x" + std::to_string(height_));
  const std::string depth = file("SK_depth_");
  frame_.has_depth = fs::is_regular_file(depth);
  if (frame_.has_depth) frame_.depth_mm = read_stb_depth(depth);
  const std::string mask = file("mask_");
  frame_.has_mask = fs::is_regular_file(mask);
  if (frame_.has_mask) frame_.mask = read_png_grey(mask);
  const std::string disparity = file("BB_disp_");
  frame_.has_disparity = fs::is_regular_file(disparity);
  if (frame_.has_disparity) {
    const ImageU16 d = read_png_u16(disparity);
    frame_.disparity = ImageF32(d.width, d.height);
    for (std::size_t k = 0; k < d.pixels.size(); ++k) frame_.disparity.pixels[k] = d.pixels[k] / kDisparityPngScale;
  }
  auto check_size = [&](bool present, const auto& image, const char* stem) {
    if (present && (image.width != width_ || image.height != height_))
      throw Error("STB frame " + i + ": " + stem + i + ".png is " + std::to_string(image.width) + "x" +
                  std::to_string(image.height) + ", the sequence is " + std::to_string(width_) + "x" +
                  std::to_string(height_));
  };
  check_size(frame_.has_depth, frame_.depth_mm, "SK_depth_");
  check_size(frame_.has_mask, frame_.mask, "mask_");
  check_size(frame_.has_disparity, frame_.disparity, "BB_disp_");
  frame_.has_pose = !poses_.empty();
  if (frame_.has_pose) {
    frame_.pose = poses_[next_];
    frame_.hand_scale = hand_scale_[next_];
  }
  frame_.index = next_;
  frame_.timestamp_ns = next_ * kFramePeriodNs;
  frame_.has_joints = true;
  frame_.joints = labels_[next_];
  ++next_;
  return &frame_;
}

}  // namespace sh

#include "input/stb.hpp"

#include <matio.h>

#include <filesystem>
#include <memory>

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
  if (!std::filesystem::is_regular_file(mat_path))
    throw Error("label file '" + mat_path + "' does not exist");
  std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(mat_path.c_str(), MAT_ACC_RDONLY));
  if (!mat) throw Error("'" + mat_path + "' is not a readable MATLAB file");
  std::unique_ptr<matvar_t, VarFreer> var(Mat_VarRead(mat.get(), "handPara"));
  if (!var) throw Error("'" + mat_path + "' has no variable handPara");
  if (var->class_type != MAT_C_DOUBLE || var->rank != 3 || var->dims[0] != 3 || var->dims[1] != 21 ||
      var->isComplex || !var->data)
    throw Error("'" + mat_path + "': handPara must be a real 3 x 21 x N double array");
  const std::size_t frames = var->dims[2];
  const auto* data = static_cast<const double*>(var->data);
  std::vector<HandJoints> labels(frames);
  for (std::size_t n = 0; n < frames; ++n)  // column-major: (axis, joint, frame)
    for (std::size_t j = 0; j < 21; ++j)
      for (std::size_t a = 0; a < 3; ++a)
        labels[n][j][a] = static_cast<float>(data[a + 3 * (j + 21 * n)]);
  return labels;
}

ImageU16 read_stb_depth(const std::string& png_path) {
  const ImageU8 rgb = read_png_rgb(png_path);
  ImageU16 depth(rgb.width, rgb.height, 1);
  for (std::size_t i = 0; i < depth.pixels.size(); ++i)
    depth.pixels[i] = static_cast<std::uint16_t>(rgb.pixels[3 * i] + 256 * rgb.pixels[3 * i + 1]);
  return depth;
}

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
      throw Error("STB frame " + i + " is " + std::to_string(im->width) + "x" +
                  std::to_string(im->height) + ", the sequence is " + std::to_string(width_) + "x" +
                  std::to_string(height_));
  const std::string depth = file("SK_depth_");
  frame_.has_depth = fs::is_regular_file(depth);
  if (frame_.has_depth) frame_.depth_mm = read_stb_depth(depth);
  frame_.index = next_;
  frame_.timestamp_ns = next_ * kFramePeriodNs;
  frame_.has_joints = true;
  frame_.joints = labels_[next_];
  ++next_;
  return &frame_;
}

}  // namespace sh

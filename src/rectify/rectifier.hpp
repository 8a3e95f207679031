#pragma once
#include <cstdint>
#include <vector>

#include "core/buffer_list.hpp"
#include "image/image.hpp"
#include "input/rig.hpp"
#include "rectify/calibration.hpp"

namespace sh {

// One camera's rectification table: for each rectified pixel, its source position in
// the raw image in 1/32 px (OpenCV's INTER_BITS), split into the top-left tap of the
// bilinear 2x2 block and the two 5-bit fractions. Blocks that leave the raw image are
// listed apart and blended with black outside (OpenCV's BORDER_CONSTANT, 0).
class RemapTable {
 public:
  // R: the rectifying rotation, P: the new projection (3x4) for width x height output.
  RemapTable(const CameraIntrinsics& camera, const std::array<double, 9>& R, const std::array<double, 12>& P,
             int raw_width, int raw_height, int width, int height);

  // `raw` is grey or RGB of the raw size; `out` of the table's size and raw's channels.
  void apply(const ImageU8& raw, ImageU8& out) const;

  int width() const { return width_; }
  int height() const { return height_; }
  int border_pixels() const { return static_cast<int>(border_.size()); }
  std::size_t heap_bytes() const {
    return sh::heap_bytes(tap_) + sh::heap_bytes(frac_x_) + sh::heap_bytes(frac_y_) + sh::heap_bytes(border_);
  }

 private:
  struct BorderPixel {
    int32_t index;  // in the output
    int32_t x, y;   // the block's top-left tap in the raw image (may be outside)
    uint8_t frac_x, frac_y;
  };

  void add_pixel(int index, double u, double v);
  void apply_border(const ImageU8& raw, ImageU8& out) const;

  int raw_width_, raw_height_, width_, height_;
  std::vector<int32_t> tap_;
  std::vector<uint8_t> frac_x_, frac_y_;
  std::vector<BorderPixel> border_;
};

// Both cameras' tables, computed at start-up from a calibration (stereoRectify's R1..P2,
// computed when the file has none), and the rectified rig they give. Per frame it only
// remaps into the caller's images, which it sizes on their first use.
class Rectifier {
 public:
  Rectifier(const StereoCalibration& calibration, int width, int height);

  // Raw images of the calibration's size, both grey or both RGB.
  void rectify(const ImageU8& left_raw, const ImageU8& right_raw, ImageU8& left, ImageU8& right) const;

  const StereoRig& rig() const { return rig_; }
  const StereoCalibration& calibration() const { return calibration_; }
  void account(BufferList& buffers) const { buffers.add("remap tables", left_.heap_bytes() + right_.heap_bytes()); }

 private:
  StereoCalibration calibration_;
  StereoRig rig_;
  RemapTable left_, right_;
};

}  // namespace sh

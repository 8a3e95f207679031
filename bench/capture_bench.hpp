#pragma once
// Camera frames for the capture benchmarks, bench_capture (host time) and capture_frames
// (AArch64 instruction counts). A JPEG's decoding cost depends on its content, so the
// MJPEG frame is a camera's view, neither flat nor noise: the synthetic B1 pair (a hand
// counting before a floral backdrop, with the renderer's optical blur and sensor noise)
// side by side, encoded as UVC cameras send MJPEG. At 2560x720 it takes about 0.26 bytes
// a pixel, near the real STB B1 pair's 0.29-0.32 at the same settings. The YUYV kernels'
// cost does not depend on the values: a fixed pattern serves.
#include <turbojpeg.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "synth/synth_source.hpp"

namespace sh::bench {

// A side-by-side UVC camera's eye: 65 degrees across, square pixels, the optical centre
// in the middle, 60 mm between the eyes. The wider view than the synthetic default
// (STB's 42 degrees) packs more of the backdrop's texture into each pixel, as such
// cameras see it.
inline StereoRig side_by_side_eye(int width, int height) {
  StereoRig rig;
  rig.width = width;
  rig.height = height;
  rig.fx = rig.fy = 0.5f * static_cast<float>(width) / std::tan(0.5f * 65.0f * 3.14159265f / 180.0f);
  rig.cx = 0.5f * static_cast<float>(width);
  rig.cy = 0.5f * static_cast<float>(height);
  rig.baseline_mm = 60.0f;
  return rig;
}

// Frame 0 of synthetic B1 Counting, left eye then right eye in each row of a width x
// height RGB frame (width even).
inline ImageU8 side_by_side_scene(int width, int height) {
  synth::SynthOptions o;
  o.frames = 1;
  o.rig = side_by_side_eye(width / 2, height);
  synth::SynthSource source(o);
  const StereoFrame& f = *source.next();
  ImageU8 frame(width, height, 3);
  const std::size_t eye_bytes = static_cast<std::size_t>(f.left.stride());
  for (int y = 0; y < height; ++y) {
    std::memcpy(frame.row(y), f.left.row(y), eye_bytes);
    std::memcpy(frame.row(y) + eye_bytes, f.right.row(y), eye_bytes);
  }
  return frame;
}

// `rgb` as a UVC camera's MJPEG frame: quality 85, 4:2:2 chroma.
inline std::vector<std::uint8_t> uvc_jpeg(const ImageU8& rgb) {
  tjhandle h = tjInitCompress();
  unsigned char* jpeg = nullptr;
  unsigned long bytes = 0;
  const bool failed = !h || tjCompress2(h, rgb.pixels.data(), rgb.width, static_cast<int>(rgb.stride()), rgb.height,
                                        TJPF_RGB, &jpeg, &bytes, TJSAMP_422, 85, 0) != 0;
  const std::string why = failed ? tjGetErrorStr2(h) : "";
  std::vector<std::uint8_t> out(jpeg, jpeg + (failed ? 0 : bytes));
  tjFree(jpeg);
  if (h) tjDestroy(h);
  if (failed) throw Error("JPEG encode: " + why);
  return out;
}

// width x height YUYV (2 bytes a pixel).
inline std::vector<std::uint8_t> yuyv_pattern(int width, int height) {
  std::vector<std::uint8_t> yuyv(std::size_t(width) * height * 2);
  for (std::size_t i = 0; i < yuyv.size(); ++i) yuyv[i] = static_cast<std::uint8_t>(i * 37 + i / 2048);
  return yuyv;
}

}  // namespace sh::bench

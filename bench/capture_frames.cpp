// Converts FRAMES camera frames of WIDTHxHEIGHT to RGB, for instruction counts under
// qemu-insn: yuyv (the NEON kernel), yuyv-scalar (its twin), or mjpeg (a side-by-side
// frame through our decoder, encoded at start-up: capture_bench.hpp). Count N and N + K
// frames and divide the difference by K, so that the frame's making cancels.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "capture_bench.hpp"
#include "platform/mjpeg_decoder.hpp"
#include "simd/colour.hpp"

namespace {

long convert_yuyv(void (*convert)(const std::uint8_t*, int, std::uint8_t*), int width, int height, int frames) {
  const std::vector<std::uint8_t> yuyv = sh::bench::yuyv_pattern(width, height);
  std::vector<std::uint8_t> rgb(std::size_t(width) * height * 3);
  long sum = 0;
  for (int f = 0; f < frames; ++f) {
    for (int y = 0; y < height; ++y)
      convert(yuyv.data() + std::size_t(y) * width * 2, width, rgb.data() + std::size_t(y) * width * 3);
    sum += rgb[rgb.size() / 2] + rgb[rgb.size() / 3];
  }
  return sum;
}

long decode_mjpeg(int width, int height, int frames) {
  const std::vector<std::uint8_t> jpeg = sh::bench::uvc_jpeg(sh::bench::side_by_side_scene(width, height));
  std::printf("jpeg_bytes=%zu\n", jpeg.size());
  sh::platform::MjpegDecoder decoder;
  sh::ImageU8 rgb(width, height, 3);
  long sum = 0;
  for (int f = 0; f < frames; ++f) {
    if (!decoder.decode(jpeg.data(), jpeg.size(), rgb)) throw sh::Error(decoder.error());
    sum += rgb.pixels[rgb.pixels.size() / 2] + rgb.pixels[rgb.pixels.size() / 3];
  }
  return sum;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc == 4 ? argv[1] : "";
  int width = 0, height = 0;
  const int frames = argc == 4 ? std::atoi(argv[3]) : 0;
  if ((mode != "yuyv" && mode != "yuyv-scalar" && mode != "mjpeg") || frames < 1 ||
      std::sscanf(argv[2], "%dx%d", &width, &height) != 2 || width < 16 || height < 16 || width > 8192 ||
      height > 8192 || width % 2 != 0) {
    std::fprintf(stderr, "usage: capture_frames yuyv|yuyv-scalar|mjpeg WIDTHxHEIGHT FRAMES (WIDTH even)\n");
    return 2;
  }
  try {
    const long sum = mode == "mjpeg"         ? decode_mjpeg(width, height, frames)
                     : mode == "yuyv-scalar" ? convert_yuyv(sh::simd::yuyv_to_rgb_scalar, width, height, frames)
                                             : convert_yuyv(sh::simd::yuyv_to_rgb_neon, width, height, frames);
    std::printf("%s %dx%d frames=%d checksum=%ld\n", mode.c_str(), width, height, frames, sum);
  } catch (const sh::Error& e) {
    std::fprintf(stderr, "capture_frames: %s\n", e.what());
    return 1;
  }
  return 0;
}

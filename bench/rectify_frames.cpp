// Rectifies FRAMES generated raw pairs of WIDTHxHEIGHT (RGB), for instruction counts
// under qemu-insn: count N and N + K frames, divide the difference by K, so that the
// tables' construction cancels.
#include <cstdio>
#include <cstdlib>

#include "rectify_bench.hpp"

int main(int argc, char** argv) {
  int width = 0, height = 0;
  const int frames = argc == 3 ? std::atoi(argv[2]) : 0;
  if (frames < 1 || std::sscanf(argv[1], "%dx%d", &width, &height) != 2 || width < 16 || height < 16 || width > 8192 ||
      height > 8192) {
    std::fprintf(stderr, "usage: rectify_frames WIDTHxHEIGHT FRAMES\n");
    return 2;
  }
  const sh::Rectifier rectifier(sh::bench::generated_calibration(width, height), width, height);
  const sh::ImageU8 left_raw = sh::bench::textured_image(width, height, 3);
  const sh::ImageU8 right_raw = sh::bench::textured_image(width, height, 3);
  sh::ImageU8 left, right;
  long sum = 0;
  for (int f = 0; f < frames; ++f) {
    rectifier.rectify(left_raw, right_raw, left, right);
    sum += left.pixels[left.pixels.size() / 2] + right.pixels[right.pixels.size() / 3];
  }
  std::printf("%dx%d frames=%d checksum=%ld\n", width, height, frames, sum);
  return 0;
}

// Runs the background model's NEON or scalar kernel on FRAMES frames of 640x480 (a warm
// model, a waving hand), for instruction counts under qemu-insn: count N and N + K frames,
// divide the difference by K, so that rendering and warm-up cancel.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "background_bench.hpp"

int main(int argc, char** argv) {
  const std::string kernel = argc == 3 ? argv[1] : "";
  const int frames = argc == 3 ? std::atoi(argv[2]) : 0;
  if (frames < 1 || (kernel != "neon" && kernel != "scalar")) {
    std::fprintf(stderr, "usage: background_frames neon|scalar FRAMES\n");
    return 2;
  }
  sh::bench::BackgroundBench bench(kernel == "neon" ? sh::simd::gmm_update_neon : sh::simd::gmm_update_scalar, 16);
  long on = 0;
  for (int f = 0; f < frames; ++f) {
    bench.frame();
    for (auto v : bench.foreground()) on += v != 0;
  }
  std::printf("kernel=%s frames=%d foreground pixels=%ld\n", kernel.c_str(), frames, on);
  return 0;
}

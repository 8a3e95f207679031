// Runs the traditional stereo on N frames of a generated 640x480 scene, single-threaded,
// for instruction counts under qemu-insn: count N and N + K frames, divide by K.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "eval/scene.hpp"
#include "stereo/stereo.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: stereo_frames FRAMES [NUM_DISP] [grey|rgb] [fast|exact]\n");
    return 2;
  }
  const int frames = std::atoi(argv[1]);
  const int num = argc > 2 ? std::atoi(argv[2]) : 128;
  const sh::SyntheticScene scene = sh::make_layered_scene(640, 480, 1);
  sh::StereoConfig c;
  c.width = 640;
  c.height = 480;
  c.num_disparities = num;
  c.guide = argc > 3 && std::string(argv[3]) == "rgb" ? sh::GuideKind::rgb : sh::GuideKind::grey;
  if (argc > 4 && std::string(argv[4]) == "exact") {  // the exact filter and its tuning
    c.subsample = 1;
    c.radius = 9;
    c.eps = 0.0003f;
  }
  sh::TraditionalStereo stereo(c);
  double sum = 0;
  for (int f = 0; f < frames; ++f) sum += stereo.compute(scene.left, scene.right).disparity.at(320, 240);
  std::printf("frames=%d num_disp=%d checksum=%.3f\n", frames, num, sum);
  return 0;
}

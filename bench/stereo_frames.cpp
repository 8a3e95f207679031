// Runs the traditional stereo (or, with "seg", the whole segmentation stage: skin lookup,
// constrained stereo, hand mask) on N frames of a generated 640x480 scene, single-threaded,
// for instruction counts under qemu-insn: count N and N + K frames, divide by K. With
// "semiglobal" the semi-global aggregation replaces the guided filter where it can.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "eval/scene.hpp"
#include "segment/hand_segmenter.hpp"
#include "skin/skin_model.hpp"
#include "stereo/constrained_stereo.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: stereo_frames FRAMES [NUM_DISP] [grey|rgb] [fast|exact|seg] [guided|semiglobal]\n");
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
  if (argc > 5 && std::string(argv[5]) == "semiglobal") c.aggregation = sh::Aggregation::semiglobal;
  double sum = 0;
  if (argc > 4 && std::string(argv[4]) == "seg") {
    const sh::SkinModel skin = sh::SkinModel::generic();
    sh::ConstrainedStereo stereo(c);
    sh::HandSegmenter segmenter(640, 480, 822.79f * 120.054f);
    sh::ImageU8 p_skin(640, 480);
    for (int f = 0; f < frames; ++f) {
      skin.lookup(scene.left, p_skin);
      const sh::ImageF32& disparity = stereo.compute(scene.left, scene.right, p_skin);
      sum += segmenter.segment(p_skin, disparity, &stereo.unsupported()).at(320, 240);
    }
    std::printf("frames=%d num_disp=%d segmentation checksum=%.3f\n", frames, num, sum);
    return 0;
  }
  sh::TraditionalStereo stereo(c);
  for (int f = 0; f < frames; ++f) sum += stereo.compute(scene.left, scene.right).disparity.at(320, 240);
  std::printf("frames=%d num_disp=%d checksum=%.3f\n", frames, num, sum);
  return 0;
}

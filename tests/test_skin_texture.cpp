// The synthetic skin carries as much texture for stereo as the real STB frame's palm
// (../shared/data/stb, B1Counting frame 0): the generator's default is calibrated on it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "eval/texture.hpp"
#include "image/png_io.hpp"
#include "input/stb.hpp"
#include "synth/synth_source.hpp"

namespace {

using namespace sh;

const std::string kStb = std::string(STEREOHAND_DATA_DIR) + "/stb";
constexpr float kPalmRadius = 22;  // px around the palm centre: palm only, at both data sets' distances

// Pixels within kPalmRadius of the projected palm centre (joint 0), and, where a mask is
// given, at least `inset` px (city-block) inside it.
ImageU8 palm_region(const StereoRig& rig, const HandJoints& joints, const ImageU8* mask, int inset) {
  ImageU8 region(rig.width, rig.height);
  const auto& c = joints[0];
  const float u = rig.fx * c[0] / c[2] + rig.cx, v = rig.fy * c[1] / c[2] + rig.cy;
  for (int y = 0; y < rig.height; ++y)
    for (int x = 0; x < rig.width; ++x) {
      if (std::hypot(x - u, y - v) >= kPalmRadius) continue;
      bool inside = true;
      for (int dy = -inset; mask && inside && dy <= inset; ++dy)
        for (int dx = std::abs(dy) - inset; inside && dx <= inset - std::abs(dy); ++dx) {
          const int xx = x + dx, yy = y + dy;
          inside = xx >= 0 && yy >= 0 && xx < rig.width && yy < rig.height && mask->at(xx, yy);
        }
      region.at(x, y) = inside ? 1 : 0;
    }
  return region;
}

double real_palm() {
  const StereoRig rig;  // STB's Bumblebee2
  const HandJoints joints = load_stb_labels(kStb + "/labels/B1Counting_BB.mat")[0];
  const ImageU8 left = read_png_rgb(kStb + "/images/B1Counting/BB_left_0.png");
  const ImageU8 right = read_png_rgb(kStb + "/images/B1Counting/BB_right_0.png");
  ImageF32 disparity(rig.width, rig.height);
  for (float& d : disparity.pixels) d = rig.disparity(joints[0][2]);
  return shared_texture(left, right, palm_region(rig, joints, nullptr, 0), disparity);
}

// Median over frames 0, 10, .. 40 of B1's two sequences where the palm shows, with the
// exact disparity as reference.
double synthetic_palm(float skin_texture) {
  std::vector<double> per_frame;
  for (const synth::Motion motion : {synth::Motion::counting, synth::Motion::random}) {
    synth::SynthOptions o;
    o.motion = motion;
    o.frames = 41;
    o.skin_texture = skin_texture;
    const synth::SynthSequence seq(o);
    synth::Renderer renderer(o.rig, o.render);
    synth::RenderedFrame f = synth::make_rendered_frame(o.rig);
    for (int frame = 0; frame <= 40; frame += 10) {
      const synth::SynthTruth t = seq.render(frame, renderer, f);
      const ImageU8 region = palm_region(o.rig, t.joints, &f.mask, 8);
      long pixels = 0;
      for (const std::uint8_t r : region.pixels) pixels += r;
      if (pixels >= 100) per_frame.push_back(shared_texture(f.left, f.right, region, f.disparity));
    }
  }
  EXPECT_GE(per_frame.size(), 6u);
  if (per_frame.empty()) return -1;
  std::nth_element(per_frame.begin(), per_frame.begin() + per_frame.size() / 2, per_frame.end());
  return per_frame[per_frame.size() / 2];
}

TEST(SkinTexture, SyntheticPalmSharesAsMuchTextureAsTheRealOne) {
  const double real = real_palm();
  const double textured = synthetic_palm(synth::SynthOptions{}.skin_texture);
  const double plain = synthetic_palm(0);
  std::cout << "shared texture on the palm: real " << real << ", synthetic " << textured << " (plain skin " << plain
            << ")\n";
  EXPECT_GT(real, 0.45);  // the real palm's creases and mottling match between the views
  EXPECT_NEAR(textured, real, 0.06);
  EXPECT_LT(plain, real - 0.2);  // plain skin is mostly noise to stereo
}

}  // namespace

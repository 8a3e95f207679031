// Skin model, background subtraction and hand segmentation on generated data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include "core/error.hpp"
#include "eval/hand_error.hpp"
#include "expect_error.hpp"
#include "segment/hand_segmenter.hpp"
#include "segment/region_holes.hpp"
#include "skin/background_gmm.hpp"
#include "skin/skin_model.hpp"
#include "synth/synth_source.hpp"

namespace {

namespace fs = std::filesystem;

TEST(SkinModel, GenericModelSeparatesSkinFromSkyAndGreen) {
  const sh::SkinModel m = sh::SkinModel::generic();
  EXPECT_GT(m.probability(220, 160, 130), 180);  // fair skin
  EXPECT_GT(m.probability(140, 90, 60), 150);    // darker skin
  EXPECT_LT(m.probability(60, 120, 220), 20);    // sky blue
  EXPECT_LT(m.probability(40, 160, 40), 20);     // green
  EXPECT_LT(m.probability(250, 250, 250), 30);   // white wall
}

TEST(SkinModel, SavedModelLoadsBackAndBadFilesSayWhy) {
  const fs::path dir = fs::temp_directory_path() / "stereohand-skin-model";
  fs::create_directories(dir);
  const std::string path = (dir / "skin.bin").string();
  const sh::SkinModel m = sh::SkinModel::generic();
  m.save(path);
  EXPECT_EQ(sh::SkinModel::load(path).table(), m.table());

  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& b) { std::ofstream(path, std::ios::binary) << b; };
  std::string flipped = bytes;
  flipped[100] ^= 1;
  write(flipped);
  expect_error([&] { sh::SkinModel::load(path); }, "corrupt (checksum mismatch)");
  write(bytes.substr(0, bytes.size() / 2));
  expect_error([&] { sh::SkinModel::load(path); }, "wrong size");
  std::string other_version = bytes;
  other_version[8] = 9;
  write(other_version);
  expect_error([&] { sh::SkinModel::load(path); }, "has version 9");
  write("hello");
  expect_error([&] { sh::SkinModel::load(path); }, "is not a stereohand skin model");
  expect_error([&] { sh::SkinModel::load((dir / "missing.bin").string()); }, "cannot be opened");
  fs::remove_all(dir);
}

TEST(BackgroundGmm, StaticSceneIsBackgroundAMovingSquareIsNot) {
  const int w = 64, h = 48;
  sh::BackgroundGmm gmm(w, h);
  sh::ImageU8 frame(w, h, 3), fg(w, h);
  for (int t = 0; t < 60; ++t) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        // From frame 30 a square moves right 2 px per frame (as fast as a waving hand).
        const bool square = t >= 30 && x >= 2 * (t - 30) - 10 && x < 2 * (t - 30) && y >= 10 && y < 20;
        const int noise = (x * 7 + y * 13 + t * 5) % 5 - 2;
        for (int c = 0; c < 3; ++c)
          frame.at(x, y, c) = static_cast<std::uint8_t>(square ? 220 - 40 * c : 60 + 2 * x + c * 10 + noise);
      }
    gmm.apply(frame, fg);
    if (t == 29) {  // after learning: all background
      long on = 0;
      for (auto v : fg.pixels) on += v != 0;
      EXPECT_LT(on, w * h / 100);
    }
  }
  // The square at frame 59 covers x 48..57, y 10..19.
  long hits = 0, false_alarms = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool square = x >= 48 && x < 58 && y >= 10 && y < 20;
      (square ? hits : false_alarms) += fg.at(x, y) != 0;
    }
  EXPECT_GE(hits, 95);
  EXPECT_LE(false_alarms, 20);
}

TEST(BackgroundGmm, BadConfigurationsAndSizesNameTheProblem) {
  auto with = [](auto change) {
    sh::BackgroundGmmConfig c;
    change(c);
    return c;
  };
  expect_error([&] { sh::BackgroundGmm(8, 8, with([](auto& c) { c.complexity = 1; })); }, "complexity c_T");
  expect_error([&] { sh::BackgroundGmm(8, 8, with([](auto& c) { c.complexity = -0.1f; })); }, "complexity c_T");
  expect_error([&] { sh::BackgroundGmm(8, 8, with([](auto& c) { c.var_init = 100; })); }, "var_init <= var_max");
  expect_error([&] { sh::BackgroundGmm(8, 8, with([](auto& c) { c.var_threshold = 0; })); }, "var_threshold");
  expect_error([&] { sh::BackgroundGmm(8, 8, with([](auto& c) { c.background_ratio = 1.5f; })); }, "background_ratio");
  sh::BackgroundGmm gmm(8, 8);
  sh::ImageU8 frame(8, 8, 3), small(8, 7);
  expect_error([&] { gmm.apply(frame, small); }, "foreground image is not one channel of 8x8");
}

// A 5x5 hand in a 9x9 image: its ring, the ring inside it and its centre lie 1, 2 and 3
// px from the silhouette. Errors are set per pixel so every group's MAE is known.
TEST(HandDisparityError, GroupsByFlagAndDistanceToTheSilhouette) {
  const int w = 9, h = 9;
  sh::ImageF32 truth(w, h, 1, 50.0f), disparity(w, h, 1, 50.0f);
  sh::ImageU8 hand(w, h), occluded(w, h), unstable(w, h);
  for (int y = 2; y <= 6; ++y)
    for (int x = 2; x <= 6; ++x) {
      hand.at(x, y) = 255;
      const int ring = std::max(std::abs(x - 4), std::abs(y - 4));  // 2: edge, 1, 0: inside
      disparity.at(x, y) = 50.0f + (ring == 2 ? 1.0f : ring == 1 ? -2.0f : 4.0f);
    }
  occluded.at(2, 2) = 255, unstable.at(2, 2) = 255;  // edge, +1
  unstable.at(4, 4) = 255;                           // centre, +4
  occluded.at(3, 3) = 255;                           // inner ring, -2
  disparity.at(0, 0) = 90;                           // not hand: left out
  disparity.at(6, 6) = -1;                           // no disparity: left out
  sh::HandDisparityError e;
  using E = sh::HandDisparityError;
  // 24 pixels: 15 edge (+1), 8 inner ring (-2), the centre (+4).
  EXPECT_DOUBLE_EQ(e.add(disparity, truth, hand, occluded, unstable), (15 * 1.0 + 8 * 2.0 + 4.0) / 24);
  EXPECT_EQ(e.all().pixels, 24);
  EXPECT_EQ(e.by_band(E::Band::edge).pixels, 15);
  EXPECT_DOUBLE_EQ(e.by_band(E::Band::edge).mae(), 1.0);
  EXPECT_EQ(e.by_band(E::Band::near_edge).pixels, 9);  // 2 and 3 px in
  EXPECT_DOUBLE_EQ(e.by_band(E::Band::near_edge).mae(), (8 * 2.0 + 4.0) / 9);
  EXPECT_EQ(e.by_band(E::Band::inside).pixels, 0);
  EXPECT_EQ(e.by_flag(E::Flag::both).pixels, 1);
  EXPECT_DOUBLE_EQ(e.by_flag(E::Flag::unstable).mae(), 4.0);
  EXPECT_DOUBLE_EQ(e.by_flag(E::Flag::occluded).mae(), 2.0);
  EXPECT_EQ(e.by_flag(E::Flag::consistent).pixels, 21);
  EXPECT_DOUBLE_EQ(e.mean_signed(), (15 * 1.0 - 8 * 2.0 + 4.0) / 24);
  EXPECT_DOUBLE_EQ(e.share_bad2(), 1.0 / 24);  // only the centre is off by more than 2
  // Pooled over frames: a second, perfect frame halves the shares' error.
  EXPECT_DOUBLE_EQ(e.add(truth, truth, hand, occluded, unstable), 0.0);
  EXPECT_EQ(e.all().pixels, 24 + 25);
}

TEST(HandSegmenter, FindsTheNearSkinRegionNotTheFarFace) {
  const int w = 160, h = 120;
  sh::ImageU8 skin(w, h);
  sh::ImageF32 disparity(w, h, 1, 20.0f);  // background far
  auto rect = [&](int x0, int y0, int x1, int y1, std::uint8_t p, float d) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) skin.at(x, y) = p, disparity.at(x, y) = d;
  };
  const float fb = 822.79f * 120.054f;
  rect(10, 20, 50, 70, 200, fb / 1000.0f);  // a face at 1 m: larger than the hand
  rect(90, 30, 120, 60, 160, fb / 550.0f);  // the hand at 550 mm
  rect(90, 60, 120, 110, 10, fb / 560.0f);  // the sleeve: not skin
  sh::HandSegmenter seg(w, h, fb);
  const sh::ImageU8& mask = seg.segment(skin, disparity);
  ASSERT_TRUE(seg.found());
  EXPECT_NEAR(seg.hand_depth_mm(), 550.0f, 2.0f);
  EXPECT_EQ(mask.at(100, 40), 255);
  EXPECT_EQ(mask.at(30, 40), 0);
  EXPECT_EQ(mask.at(100, 80), 0);
  // The next frame follows the hand as it moves back; the face stays out.
  rect(90, 30, 120, 60, 0, 20.0f);
  rect(95, 30, 125, 60, 160, fb / 640.0f);
  seg.segment(skin, disparity);
  ASSERT_TRUE(seg.found());
  EXPECT_NEAR(seg.hand_depth_mm(), 640.0f, 2.0f);
  EXPECT_EQ(seg.mask().at(30, 40), 0);
  // No skin anywhere: lost, and it says so.
  std::fill(skin.pixels.begin(), skin.pixels.end(), 0);
  seg.segment(skin, disparity);
  EXPECT_FALSE(seg.found());
}

// A background that shares the skin's colours keeps the trained P_skin on the hand low
// (B3 at seeds 4 and 6: a median of 0.125, a fifth of the hand at 0.25 or more), and
// noise scatters it pixel by pixel. The start falls back to the mask's rule, so it still
// finds the hand; below the threshold there is still no hand; and likely skin comes
// first, so a nearer patch of unlikely skin does not win over a likely hand.
TEST(HandSegmenter, StartsOnAHandWhoseSkinProbabilityStaysLow) {
  const int w = 160, h = 120;
  const float fb = 822.79f * 120.054f;
  sh::ImageU8 skin(w, h);
  sh::ImageF32 disparity(w, h, 1, fb / 1500.0f);  // the wall
  auto rect = [&](int x0, int y0, int x1, int y1, std::uint8_t low, std::uint8_t high, float depth_mm) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) skin.at(x, y) = (x + y) % 2 ? high : low, disparity.at(x, y) = fb / depth_mm;
  };
  rect(0, 0, w, h, 5, 20, 1500);
  rect(90, 30, 120, 70, 20, 56, 600);  // 0.08 and 0.22: a mean of 0.15, no pixel at 0.25
  sh::HandSegmenter seg(w, h, fb);
  const sh::ImageU8& mask = seg.segment(skin, disparity);
  ASSERT_TRUE(seg.found());
  EXPECT_NEAR(seg.hand_depth_mm(), 600.0f, 2.0f);
  EXPECT_EQ(mask.at(105, 50), 255);
  EXPECT_EQ(mask.at(30, 50), 0);
  rect(90, 30, 120, 70, 10, 30, 600);  // a mean of 0.08
  sh::HandSegmenter below(w, h, fb);
  below.segment(skin, disparity);
  EXPECT_FALSE(below.found());
  rect(90, 30, 120, 70, 100, 100, 600);  // a likely hand
  rect(20, 30, 50, 70, 20, 56, 400);     // unlikely skin, beyond sigma_d nearer
  sh::HandSegmenter likely_first(w, h, fb);
  likely_first.segment(skin, disparity);
  ASSERT_TRUE(likely_first.found());
  EXPECT_NEAR(likely_first.hand_depth_mm(), 600.0f, 2.0f);
}

// A thumb across the palm, read a step nearer than the disparity lets regions connect,
// is still the hand, and so is a finger towards the camera 100 mm nearer; a skin-coloured
// thing touching it 100 mm behind is not, nor a speck smaller than P_hand's smoothing box.
TEST(HandSegmenter, JoinsTouchingPartsNearItsDepthAndInFrontOfIt) {
  const int w = 160, h = 120;
  const float fb = 822.79f * 120.054f;
  sh::ImageU8 skin(w, h);
  sh::ImageF32 disparity(w, h, 1, 20.0f);
  auto rect = [&](int x0, int y0, int x1, int y1, float depth_mm) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) skin.at(x, y) = 200, disparity.at(x, y) = fb / depth_mm;
  };
  rect(60, 30, 100, 70, 550);   // palm
  rect(100, 40, 115, 60, 500);  // thumb: 18 px nearer, a step that splits regions
  rect(60, 70, 100, 90, 650);   // something behind, touching the palm
  rect(115, 45, 125, 55, 580);  // the thumb's tip, read a step farther: touches the thumb only
  rect(60, 50, 63, 53, 500);    // a speck at the thumb's depth: below the mask's resolution
  rect(52, 40, 60, 50, 450);    // a finger towards the camera: 100 mm nearer, joins
  sh::HandSegmenter seg(w, h, fb);
  const sh::ImageU8& mask = seg.segment(skin, disparity);
  ASSERT_TRUE(seg.found());
  EXPECT_EQ(mask.at(80, 50), 255);
  EXPECT_EQ(mask.at(108, 50), 255);
  EXPECT_EQ(mask.at(80, 82), 0);  // 100 mm behind: stays out
  EXPECT_EQ(mask.at(120, 50), 255);
  EXPECT_EQ(mask.at(61, 51), 0);
  EXPECT_EQ(mask.at(56, 45), 255);
  sh::SegmenterConfig apart;
  apart.join_mm = 40;
  sh::HandSegmenter strict_behind(w, h, fb, apart);
  EXPECT_EQ(strict_behind.segment(skin, disparity).at(108, 50), 255);  // nearer parts follow join_front_mm
  apart.join_front_mm = 40;
  sh::HandSegmenter strict(w, h, fb, apart);
  EXPECT_EQ(strict.segment(skin, disparity).at(108, 50), 0);
  EXPECT_EQ(strict.mask().at(56, 45), 0);
  EXPECT_EQ(strict.mask().at(80, 50), 255);
  apart.join_mm = -1;
  expect_error([&] { sh::HandSegmenter bad(w, h, fb, apart); }, "join_mm");
  apart.join_mm = 60, apart.join_front_mm = -1;
  expect_error([&] { sh::HandSegmenter bad(w, h, fb, apart); }, "join_front_mm");
}

// A skin-coloured hand on a dark sleeve moves over a grey wall: the sleeve is foreground
// too, but the generic prior keeps it out of H_hand.
TEST(SkinTrainer, ForegroundSleeveDoesNotBecomeSkin) {
  const int w = 64, h = 48;
  sh::ImageU8 rgb(w, h, 3), foreground(w, h);
  auto paint = [&](int x0, int x1, std::uint8_t r, std::uint8_t g, std::uint8_t b, bool moving) {
    for (int y = 0; y < h; ++y)
      for (int x = x0; x < x1; ++x) {
        std::uint8_t* p = &rgb.pixels[3 * (static_cast<std::size_t>(y) * w + x)];
        p[0] = r, p[1] = g, p[2] = b;
        foreground.at(x, y) = moving ? 255 : 0;
      }
  };
  paint(0, w, 128, 128, 128, false);
  paint(10, 20, 200, 150, 120, true);  // hand
  paint(20, 30, 40, 40, 44, true);     // sleeve
  sh::SkinTrainer trainer;
  trainer.add(rgb, foreground);
  const sh::SkinModel model = trainer.model();
  EXPECT_EQ(model.probability(200, 150, 120), 255);
  EXPECT_EQ(model.probability(40, 40, 44), 0);
  EXPECT_EQ(model.probability(128, 128, 128), 0);
  sh::SkinTrainer no_prior(0.0f);
  no_prior.add(rgb, foreground);
  EXPECT_EQ(no_prior.model().probability(40, 40, 44), 255);
  expect_error([] { sh::SkinTrainer bad(1.5f); }, "prior floor");
}

// A palm with four fingers up and a bare forearm down: the forearm is cut at the wrist,
// the fingers stay. Without fingers (a fist) nothing is cut.
TEST(HandSegmenter, CutsTheForearmOppositeTheFingers) {
  const int w = 200, h = 240;
  const float fb = 822.79f * 120.054f, d = fb / 600.0f;
  sh::ImageU8 skin(w, h);
  sh::ImageF32 disparity(w, h, 1, 20.0f);
  auto paint = [&](auto inside) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (inside(x, y)) skin.at(x, y) = 220, disparity.at(x, y) = d;
  };
  const int cx = 100, cy = 120, r = 30;
  paint([&](int x, int y) { return (x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r; });
  paint([&](int x, int y) { return y > cy && y < h && std::abs(x - cx) <= 18; });  // forearm
  sh::HandSegmenter fist(w, h, fb);
  fist.segment(skin, disparity);
  ASSERT_TRUE(fist.found());
  EXPECT_EQ(fist.mask().at(cx, 220), 255);
  for (int f = 0; f < 4; ++f)
    paint([&](int x, int y) { return y < cy && y > 30 && std::abs(x - (cx - 24 + 16 * f)) <= 4; });
  sh::HandSegmenter seg(w, h, fb);
  const sh::ImageU8& mask = seg.segment(skin, disparity);
  ASSERT_TRUE(seg.found());
  EXPECT_NEAR(seg.palm_x(), cx, 3);
  EXPECT_NEAR(seg.palm_y(), cy, 8);
  EXPECT_NEAR(seg.palm_radius(), r, 4);
  EXPECT_EQ(mask.at(cx - 24, 40), 255);  // a fingertip
  EXPECT_EQ(mask.at(cx, cy + 20), 255);  // the palm
  // The forearm: cut two palm radii from the inscribed circle's centre (the wrist lies
  // about 1.3 out; at one the cut took the heel of the hand).
  const int cut = static_cast<int>(seg.palm_y() + 2.0f * seg.palm_radius());
  ASSERT_LT(cut + 3, h);
  EXPECT_EQ(mask.at(cx, cut - 3), 255);
  EXPECT_EQ(mask.at(cx, cut + 3), 0);
  EXPECT_EQ(mask.at(cx, h - 1), 0);
  // Missed pixels in the palm stay missed but do not shrink its circle, so the cut stays.
  for (int y = cy - 4; y <= cy + 4; ++y)
    for (int x = cx - 4; x <= cx + 4; ++x) skin.at(x, y) = 0;
  sh::HandSegmenter holed(w, h, fb);
  const sh::ImageU8& with_hole = holed.segment(skin, disparity);
  ASSERT_TRUE(holed.found());
  EXPECT_EQ(with_hole.at(cx, cy), 0);
  EXPECT_FLOAT_EQ(holed.palm_radius(), seg.palm_radius());
  EXPECT_EQ(with_hole.at(cx, cut - 3), 255);
  // A real gap (25x25 painted, about 5 % of the region after smoothing) does shrink it.
  for (int y = cy - 12; y <= cy + 12; ++y)
    for (int x = cx - 12; x <= cx + 12; ++x) skin.at(x, y) = 0;
  sh::HandSegmenter gap(w, h, fb);
  gap.segment(skin, disparity);
  ASSERT_TRUE(gap.found());
  EXPECT_LT(gap.palm_radius(), seg.palm_radius() - 5);
}

// A one-pixel square ring encloses a hole; where two of its pixels touch only at a corner,
// the hole is open to the outside (the complement of a 4-connected region is 8-connected).
TEST(RegionHoles, FillsSmallEnclosedHolesOnly) {
  const int n = 20;
  auto ring = [&](bool diagonal_break) {
    std::vector<int> b(n * n, 0);
    for (int k = 2; k <= 17; ++k) b[2 * n + k] = b[17 * n + k] = b[k * n + 17] = 1;
    for (int y = 2; y <= 17; ++y) b[y * n + (diagonal_break && y >= 10 ? 3 : 2)] = 1;
    if (diagonal_break) b[17 * n + 2] = 0;
    return b;
  };
  std::vector<int> queue(n * n);
  std::vector<int> closed = ring(false), broken = ring(true);
  sh::fill_small_holes(closed.data(), n, 0, 0, n - 1, n - 1, 1, 4.0f, queue.data());
  sh::fill_small_holes(broken.data(), n, 0, 0, n - 1, n - 1, 1, 4.0f, queue.data());
  EXPECT_EQ(closed[9 * n + 9], 1);
  EXPECT_EQ(broken[9 * n + 9], 0);
  EXPECT_EQ(closed[0], 0);
  EXPECT_EQ(closed[19 * n + 19], 0);
  // The ring has 60 pixels, its hole 14x14: at a share below 196 / 60 the hole stays.
  std::vector<int> small = ring(false);
  sh::fill_small_holes(small.data(), n, 0, 0, n - 1, n - 1, 1, 3.0f, queue.data());
  EXPECT_EQ(small[9 * n + 9], 0);
  EXPECT_EQ(std::count(small.begin(), small.end(), 1), 60);
  // Within a box of the buffer: what lies outside the box is left alone.
  std::vector<int> boxed = ring(false);
  boxed[0] = 5;
  sh::fill_small_holes(boxed.data(), n, 1, 1, n - 2, n - 2, 1, 4.0f, queue.data());
  EXPECT_EQ(boxed[9 * n + 9], 1);
  EXPECT_EQ(boxed[0], 5);
  EXPECT_EQ(boxed[1 * n + 1], 0);
}

}  // namespace

#include "eval/scene.hpp"
#include "stereo/constrained_stereo.hpp"
#include "stereo/disparity_window.hpp"

namespace {

// An infinite pull times a zero distance would be NaN costs.
TEST(ConstrainedStereo, RefusesNegativeOrInfiniteWeights) {
  sh::StereoConfig c;
  c.width = 64, c.height = 48;
  for (const float bad : {-1.0f, std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()}) {
    expect_error([&] { sh::ConstrainedStereo(c, {.alpha = bad}); }, "alpha, beta and hold must be finite");
    expect_error([&] { sh::ConstrainedStereo(c, {.beta = bad}); }, "alpha, beta and hold must be finite");
    expect_error([&] { sh::ConstrainedStereo(c, {.hold = bad}); }, "alpha, beta and hold must be finite");
  }
  for (const float bad : {-0.1f, std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()})
    expect_error([&] { sh::ConstrainedStereo(c, {.min_support = bad}); }, "min_support must be finite");
  EXPECT_NO_THROW(sh::ConstrainedStereo(c, {.alpha = 0.0f, .beta = 0.0f, .hold = 0.0f, .min_support = 0.0f}));
}

// A synthetic hand with P_skin = its GT mask: on the hand's occluded and unstable pixels
// the skin-guided disparity D^N is far closer to the truth than the traditional winner,
// and most stable pixels keep their winner. (That the final disparity gains from it is
// not yet true everywhere: docs/STATUS.md.)
TEST(ConstrainedStereo, OccludedAndUnstableHandPixelsFollowTheSkinGuidedDisparity) {
  sh::synth::SynthOptions o;
  o.background = sh::synth::Background::b4;
  o.frames = 1;
  o.rig.width = 320, o.rig.height = 240;
  o.rig.fx = o.rig.fy = 411.4f;
  o.rig.cx = 159.2f, o.rig.cy = 125.2f;
  sh::synth::SynthSource source(o);
  const sh::StereoFrame* f = source.next();
  sh::StereoConfig c;
  c.width = 320, c.height = 240;
  c.min_disparity = 48, c.num_disparities = 128;
  sh::ConstrainedStereo stereo(c);
  const sh::ImageF32& d = stereo.compute(f->left, f->right, f->mask);
  const sh::StereoResult& first = stereo.traditional();
  double raw = 0, guided = 0, stable_change = 0;
  long pulled = 0, stable = 0;
  for (std::size_t i = 0; i < d.pixels.size(); ++i) {
    const float truth = f->disparity.pixels[i];
    if (!f->mask.pixels[i] || first.raw_disparity.pixels[i] < 0 || d.pixels[i] < 0) continue;
    if (first.occluded.pixels[i] || first.unstable.pixels[i]) {
      raw += std::abs(first.raw_disparity.pixels[i] - truth);
      guided += std::abs(stereo.skin_disparity().pixels[i] - truth);
      ++pulled;
    } else {
      stable_change += std::abs(d.pixels[i] - first.raw_disparity.pixels[i]) > 0.5f;
      ++stable;
    }
  }
  ASSERT_GT(pulled, 30);
  EXPECT_LT(guided, 0.5 * raw) << "raw " << raw / pulled << " D^N " << guided / pulled;
  EXPECT_LT(stable_change / stable, 0.2);
}

// A synthetic B2 frame at the rig's full size, and stereo over its hand's disparities.
struct B2Frame {
  sh::synth::SynthSource source{[] {
    sh::synth::SynthOptions o;
    o.background = sh::synth::Background::b2;
    o.frames = 1;
    return o;
  }()};
  const sh::StereoFrame* frame = source.next();

  // Without the colour edges: the figures below were measured so, and the edges have
  // their own test.
  sh::StereoConfig stereo(sh::Aggregation aggregation) const {
    sh::StereoConfig c;
    c.width = frame->left.width, c.height = frame->left.height;
    c.min_disparity = 96, c.num_disparities = 256;
    c.aggregation = aggregation;
    c.semi_global.edge_step = 0;
    return c;
  }

  // Mean |d - GT| over the GT hand mask.
  double hand_error(const sh::ImageF32& d) const {
    double sum = 0;
    long n = 0;
    for (int y = 0; y < d.height; ++y)
      for (int x = 0; x < d.width; ++x)
        if (frame->mask.at(x, y)) sum += std::abs(d.at(x, y) - frame->disparity.at(x, y)), ++n;
    return sum / static_cast<double>(n);
  }
};

// With the hand's far end known, a hand pixel may take the first pass's disparity
// instead of D^N, no farther than that end: an occluded one a farther fill that
// matches better, or any in a run as wide as the step on its right; an unstable one its
// own winner, farther or not. On the hand the runs' fills
// carry 0.27 / 0.11 of D^N's error (semi-global / guided; x86, qemu-aarch64 and qemu-arm
// within 0.02). The per-pixel rule's carry 0.54 / 0.84 (x86; 0.90 / 0.94 on six to eight
// times the pixels without the cost test); on ARM 0.57 / 1.1-1.2, so the guided pass has
// no bar there: float rounding moves D^N and the fill, and few pixels (64) are left to it.
// The test finds the runs itself, so a changed width, step or settled test fails it.
// Every pixel not occluded within the hand's depth keeps its own winner (a consistent
// one is held there, below); of the unstable hand pixels (192 / 990 on x86) 101 / 568
// lie nearer than D^N. On this one frame those winners are
// farther off than D^N after the semi-global pass (3.69 against 2.87 px; qemu-aarch64
// 3.38 / 2.60, qemu-arm 3.10 / 2.79) and nearer after the guided one (2.49 against
// 3.98), so the test holds the rule, and the benchmark what it gains (PERFORMANCE.md).
// Without a hand every target is D^N. Host only in CI (2 min under qemu; the ARM figures
// are from when it ran there).
TEST(ConstrainedStereo, FlaggedHandPixelsMayTakeTheFirstPassWithinTheHand) {
  const B2Frame b2;
  const sh::StereoFrame* f = b2.frame;
  for (const sh::Aggregation aggregation : {sh::Aggregation::semiglobal, sh::Aggregation::guided}) {
    SCOPED_TRACE(aggregation == sh::Aggregation::guided ? "guided" : "semiglobal");
    const sh::StereoConfig c = b2.stereo(aggregation);
    sh::ConstrainedStereo stereo(c);
    sh::Rect hand{c.width, c.height, 0, 0};  // the hand's box and a margin, as live
    for (int y = 0; y < c.height; ++y)
      for (int x = 0; x < c.width; ++x)
        if (f->mask.at(x, y))
          hand = {std::min(hand.x0, x), std::min(hand.y0, y), std::max(hand.x1, x + 1), std::max(hand.y1, y + 1)};
    stereo.set_region({std::max(0, hand.x0 - 48), std::max(0, hand.y0 - 48), std::min(c.width, hand.x1 + 48),
                       std::min(c.height, hand.y1 + 48)});
    stereo.compute(f->left, f->right, f->mask);
    EXPECT_EQ(stereo.targets().pixels, stereo.skin_disparity().pixels);

    sh::DisparityWindow window(c, sh::WindowFit::slide);
    window.follow(f->mask, f->disparity);
    const int floor = window.hand_floor();
    ASSERT_GT(floor, c.min_disparity);
    stereo.set_hand_floor(floor);
    stereo.compute(f->left, f->right, f->mask);
    const sh::StereoResult& first = stereo.traditional();
    const sh::Rect& region = stereo.region();
    // Pixels taken: [0] occluded ones of the per-pixel rule, [1] those of runs the step
    // on their right explains, [2] unstable, not occluded ones; errors for [0] and [1].
    double error[2] = {}, skin_error[2] = {};
    long taken[3] = {}, unstable_nearer = 0;
    std::vector<char> explained(static_cast<std::size_t>(c.width));
    for (int y = region.y0; y < region.y1; ++y) {
      const float* fill = first.disparity.row(y);
      const std::uint8_t* occluded = first.occluded.row(y);
      const std::uint8_t* unstable = first.unstable.row(y);
      std::fill(explained.begin(), explained.end(), 0);
      for (int end = region.x0 + 1, start = end; end < region.x1; ++end) {
        if (!occluded[end - 1]) start = end;
        if (occluded[end] || start == end || start - 3 < region.x0) continue;
        const float left = fill[start - 1], step = fill[end] - left;
        bool settled = true;
        for (int x = start - 3; x < start; ++x)
          settled = settled && !occluded[x] && !unstable[x] && std::abs(fill[x] - left) <= 1.0f;
        if (settled && left >= floor && step >= 2 && std::abs(static_cast<float>(end - start) - step) <= 2)
          std::fill(explained.begin() + start, explained.begin() + end, 1);
      }
      for (int x = region.x0; x < region.x1; ++x) {
        const float target = stereo.targets().at(x, y), skin = stereo.skin_disparity().at(x, y);
        if (!occluded[x] && skin >= 0 && fill[x] >= floor) {
          ASSERT_EQ(target, fill[x]) << x << "," << y;
        }
        if (explained[x] && skin >= 0) {
          ASSERT_EQ(target, fill[x]) << x << "," << y;
        }
        if (target == skin) continue;
        ASSERT_EQ(target, fill[x]) << x << "," << y;
        ASSERT_GE(target, floor) << x << "," << y;
        if (occluded[x] && !explained[x]) {
          ASSERT_LT(target, skin) << x << "," << y;
        }
        if (!f->mask.at(x, y) || !(occluded[x] || unstable[x])) continue;
        const int rule = occluded[x] ? explained[x] : 2;
        unstable_nearer += rule == 2 && target > skin;
        ++taken[rule];
        if (rule == 2) continue;
        error[rule] += std::abs(target - f->disparity.at(x, y));
        skin_error[rule] += std::abs(skin - f->disparity.at(x, y));
      }
    }
    ASSERT_GT(taken[0], 50);
    ASSERT_GT(taken[1], 50);
    if (aggregation == sh::Aggregation::semiglobal) {
      EXPECT_LT(error[0], 0.75 * skin_error[0])
          << "per pixel " << error[0] / taken[0] << " D^N " << skin_error[0] / taken[0];
    }
    EXPECT_LT(error[1], 0.4 * skin_error[1]) << "runs " << error[1] / taken[1] << " D^N " << skin_error[1] / taken[1];
    ASSERT_GT(taken[2], 20);
    EXPECT_GT(unstable_nearer, 0) << "of " << taken[2];
  }
}

// Holding the consistent hand pixels at their first-pass disparity keeps the flagged
// pixels' targets from carrying them off, and lowers the hand's error on a B2 frame
// after the semi-global pass without colour edges: 1.28 against 1.32 px. With them (the
// default edge step 16) the gain on this frame is only 0.003 px (1.266 / 1.269), too thin
// a bar, and 0.04-0.18 px on four benchmark sequences (PERFORMANCE.md). After the guided pass it raises the error
// on this frame (1.64 / 1.56), though it lowers the benchmark's mean there too. Without
// a hand nothing is held. Host only in CI (5 min under qemu).
TEST(ConstrainedStereo, HoldingConsistentHandPixelsLowersTheHandError) {
  const B2Frame b2;
  const sh::StereoFrame* f = b2.frame;
  const sh::StereoConfig c = b2.stereo(sh::Aggregation::semiglobal);
  sh::DisparityWindow window(c, sh::WindowFit::slide);
  window.follow(f->mask, f->disparity);
  double error[2] = {};
  sh::ImageF32 without_hand[2];
  for (const float hold : {0.0f, sh::ConstrainedConfig{}.hold}) {
    sh::ConstrainedStereo stereo(c, {.hold = hold});
    without_hand[hold > 0] = stereo.compute(f->left, f->right, f->mask);
    stereo.set_hand_floor(window.hand_floor());
    error[hold > 0] = b2.hand_error(stereo.compute(f->left, f->right, f->mask));
  }
  EXPECT_EQ(without_hand[0].pixels, without_hand[1].pixels);
  EXPECT_LT(error[1], error[0]) << "held " << error[1] << " px, not held " << error[0];
}

// The colour image guides the constrained stereo's semi-global last pass: P2 is lower
// where it steps by more than edge_step, so the hand's depth may jump at its outline and
// between fingers. On a B2 frame the hand's error falls from 1.281 px with edge step 0
// to 1.266 at 16 (the default). The traditional pass takes no edges, so its result does
// not change. Host only in CI, as the two above.
TEST(ConstrainedStereo, ColourEdgesGuideTheLastPass) {
  constexpr int kEdgeStep = 16;
  const B2Frame b2;
  const sh::StereoFrame* f = b2.frame;
  double error[2] = {};
  sh::ImageF32 first[2];
  for (const bool edges : {false, true}) {
    sh::StereoConfig c = b2.stereo(sh::Aggregation::semiglobal);
    c.semi_global.edge_step = edges ? kEdgeStep : 0;
    sh::DisparityWindow window(c, sh::WindowFit::slide);
    window.follow(f->mask, f->disparity);
    sh::ConstrainedStereo stereo(c);
    stereo.set_hand_floor(window.hand_floor());
    error[edges] = b2.hand_error(stereo.compute(f->left, f->right, f->mask));
    first[edges] = stereo.traditional().disparity;
  }
  EXPECT_EQ(first[0].pixels, first[1].pixels);
  EXPECT_LT(error[1], error[0]) << "edge step " << kEdgeStep << ": " << error[1] << " px, 0: " << error[0];
}

// A skin-coloured surface beyond the search window (a face at disparity 4, touching a hand
// at 60, in a window of [48, 112)) fails the left-right check at most of its pixels, and
// its D^N there is chance matches spread over the skin. A fifth of it (x86) is
// unsupported (the bar: a sixth), none of the hand is, and the segmenter takes a
// quarter less of the face into the hand (the bar: an eighth). Random dots, so that a match 44 px off is as likely
// anywhere in the window. With min_support 0 nothing is unsupported.
TEST(ConstrainedStereo, SkinBeyondTheSearchWindowIsUnsupported) {
  const int w = 320, h = 240;
  const sh::Rect hand{200, 80, 280, 160}, face{40, 40, 200, 200};
  const auto inside = [](const sh::Rect& r, int x, int y) { return x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1; };
  sh::ImageU8 left(w, h, 3), right(w, h, 3), skin(w, h);
  std::uint32_t state = 12345;
  for (auto& v : right.pixels) v = static_cast<std::uint8_t>((state = state * 1664525u + 1013904223u) >> 24);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int xr = std::max(0, x - (inside(hand, x, y) ? 60 : 4));
      for (int k = 0; k < 3; ++k) left.at(x, y, k) = right.at(xr, y, k);
      skin.at(x, y) = inside(hand, x, y) || inside(face, x, y) ? 255 : 0;
    }
  sh::StereoConfig c;
  c.width = w, c.height = h;
  c.min_disparity = 48, c.num_disparities = 64;
  long face_in_mask[2] = {}, face_pixels = 0;
  for (const bool rule : {true, false}) {
    SCOPED_TRACE(rule ? "min_support default" : "min_support 0");
    sh::ConstrainedStereo stereo(c, {.min_support = rule ? sh::ConstrainedConfig{}.min_support : 0.0f});
    const sh::ImageF32& d = stereo.compute(left, right, skin);
    sh::HandSegmenter segmenter(w, h, 1000.0f);
    const sh::ImageU8& mask = segmenter.segment(skin, d, &stereo.unsupported());
    long pixels[2] = {}, occluded[2] = {}, unsupported[2] = {}, in_mask[2] = {};  // hand, face
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (const int k : {0, 1})
          if (inside(k ? face : hand, x, y)) {
            pixels[k] += 1;
            occluded[k] += stereo.traditional().occluded.at(x, y) != 0;
            unsupported[k] += stereo.unsupported().at(x, y) != 0;
            in_mask[k] += mask.at(x, y) != 0;
          }
    std::printf("%s: hand %ld px, %ld occluded, %ld unsupported, %ld in the mask; face %ld, %ld, %ld, %ld\n",
                rule ? "default" : "min_support 0", pixels[0], occluded[0], unsupported[0], in_mask[0], pixels[1],
                occluded[1], unsupported[1], in_mask[1]);
    EXPECT_LE(unsupported[0], pixels[0] / 100);
    EXPECT_GE(in_mask[0], pixels[0] * 95 / 100);
    EXPECT_GT(occluded[1], pixels[1] / 2);
    if (rule)
      EXPECT_GE(unsupported[1], pixels[1] / 6);
    else
      EXPECT_EQ(unsupported[1], 0);
    face_in_mask[rule] = in_mask[1];
    face_pixels = pixels[1];
  }
  EXPECT_LT(face_in_mask[1], face_in_mask[0] - face_pixels / 8);
}

}  // namespace

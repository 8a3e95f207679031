// The hand segmenter and the region hole filling on generated data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "expect_error.hpp"
#include "segment/hand_segmenter.hpp"
#include "segment/region_holes.hpp"

namespace {

TEST(HandSegmenter, FindsTheNearSkinRegionNotTheFarFace) {
  const int w = 160, h = 120;
  sh::ImageU8 skin(w, h);
  sh::ImageF32 disparity(w, h, 1, 20.0f);  // background far
  auto rect = [&](int x0, int y0, int x1, int y1, std::uint8_t p, float d) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        skin.at(x, y) = p;
        disparity.at(x, y) = d;
      }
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

// The hand leaves and the segmenter falls to the face behind it, and doubts it; when the
// hand comes back in front, following keeps the face, and looking around takes the hand
// again. A first start on the face is not doubted: there was no hand.
TEST(HandSegmenter, DoubtsAFaceItFellToAndTakesTheNearerHandWhenLookingAround) {
  const int w = 160, h = 120;
  const float fb = 822.79f * 120.054f;
  sh::ImageU8 skin(w, h);
  sh::ImageF32 disparity(w, h, 1, 20.0f);
  auto rect = [&](int x0, int y0, int x1, int y1, std::uint8_t p, float d) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        skin.at(x, y) = p;
        disparity.at(x, y) = d;
      }
  };
  rect(10, 20, 50, 70, 200, fb / 1000.0f);  // the face
  sh::HandSegmenter first(w, h, fb);
  first.segment(skin, disparity);
  EXPECT_NEAR(first.hand_depth_mm(), 1000.0f, 2.0f);
  EXPECT_FALSE(first.doubtful());

  rect(90, 30, 120, 60, 160, fb / 550.0f);  // the hand
  sh::HandSegmenter seg(w, h, fb);
  seg.segment(skin, disparity);
  EXPECT_NEAR(seg.hand_depth_mm(), 550.0f, 2.0f);
  rect(90, 30, 120, 60, 0, 20.0f);  // it leaves
  seg.segment(skin, disparity);
  EXPECT_FALSE(seg.found());
  seg.segment(skin, disparity);
  EXPECT_NEAR(seg.hand_depth_mm(), 1000.0f, 2.0f);
  EXPECT_TRUE(seg.doubtful());
  rect(90, 30, 120, 60, 160, fb / 550.0f);  // it comes back
  seg.segment(skin, disparity);
  EXPECT_FALSE(seg.switched());
  EXPECT_NEAR(seg.hand_depth_mm(), 1000.0f, 2.0f);
  seg.look_around();
  const sh::ImageU8& mask = seg.segment(skin, disparity);
  EXPECT_TRUE(seg.switched());
  EXPECT_FALSE(seg.doubtful());
  EXPECT_NEAR(seg.hand_depth_mm(), 550.0f, 2.0f);
  EXPECT_EQ(mask.at(100, 40), 255);
  EXPECT_EQ(mask.at(30, 40), 0);
  // Looking around again finds the hand it follows: no switch.
  seg.look_around();
  seg.segment(skin, disparity);
  EXPECT_FALSE(seg.switched());
  EXPECT_NEAR(seg.hand_depth_mm(), 550.0f, 2.0f);
}

// A background that shares the skin's colours (as B3's does) keeps the trained P_skin on
// the hand low, and noise scatters it pixel by pixel. The start falls back to the mask's rule, so it still
// finds the hand; below the threshold there is still no hand; and likely skin comes
// first, so a nearer patch of unlikely skin does not win over a likely hand.
TEST(HandSegmenter, StartsOnAHandWhoseSkinProbabilityStaysLow) {
  const int w = 160, h = 120;
  const float fb = 822.79f * 120.054f;
  sh::ImageU8 skin(w, h);
  sh::ImageF32 disparity(w, h, 1, fb / 1500.0f);  // the wall
  auto rect = [&](int x0, int y0, int x1, int y1, std::uint8_t low, std::uint8_t high, float depth_mm) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        skin.at(x, y) = (x + y) % 2 ? high : low;
        disparity.at(x, y) = fb / depth_mm;
      }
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
      for (int x = x0; x < x1; ++x) {
        skin.at(x, y) = 200;
        disparity.at(x, y) = fb / depth_mm;
      }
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
  apart.join_mm = 60;
  apart.join_front_mm = -1;
  expect_error([&] { sh::HandSegmenter bad(w, h, fb, apart); }, "join_front_mm");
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
        if (inside(x, y)) {
          skin.at(x, y) = 220;
          disparity.at(x, y) = d;
        }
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
  // about 1.3 out; a cut at one radius would take the heel of the hand).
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

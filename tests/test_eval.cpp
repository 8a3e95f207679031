// The evaluation's scorers on hand-made disparities: the hand's disparity error by flag
// and distance to the silhouette, and Middlebury's bad-pixel rates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "eval/hand_error.hpp"
#include "eval/middlebury.hpp"

namespace {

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
  occluded.at(2, 2) = 255;  // edge, +1
  unstable.at(2, 2) = 255;
  unstable.at(4, 4) = 255;  // centre, +4
  occluded.at(3, 3) = 255;  // inner ring, -2
  disparity.at(0, 0) = 90;  // not hand: left out
  disparity.at(6, 6) = -1;  // no disparity: left out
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

TEST(Middlebury, ScorerCountsBadPixelsPerMask) {
  sh::MiddleburyScene s;
  s.scale = 4;
  s.gt = sh::ImageU8(4, 1, 1);
  s.gt.pixels = {40, 40, 40, 40};  // disparity 10
  s.nonocc = s.all = s.disc = sh::ImageU8(4, 1, 1, 255);
  s.disc.pixels = {255, 0, 0, 0};
  sh::ImageF32 d(4, 1, 1);
  d.pixels = {10.0f, 11.0f, 11.5f, 8.0f};  // good, good (= 1 px), bad, bad
  const auto r = sh::bad_pixel_rates(d, s);
  EXPECT_DOUBLE_EQ(r.nonocc, 50.0);
  EXPECT_DOUBLE_EQ(r.disc, 0.0);
}

}  // namespace

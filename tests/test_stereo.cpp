#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "core/thread_pool.hpp"
#include "eval/scene.hpp"
#include "stereo/census_cost.hpp"
#include "stereo/constrained_stereo.hpp"
#include "stereo/disparity_window.hpp"
#include "stereo/stereo.hpp"

namespace {

sh::StereoConfig small_config(const sh::SyntheticScene& s) {
  sh::StereoConfig c;
  c.width = s.left.width;
  c.height = s.left.height;
  c.min_disparity = s.min_disparity;
  c.num_disparities = s.num_disparities;
  c.census = {7, 7};
  c.radius = 3;
  return c;
}

double bad_rate(const sh::ImageF32& d, const sh::SyntheticScene& s) {
  long bad = 0, total = 0;
  for (std::size_t i = 0; i < d.pixels.size(); ++i)
    if (s.visible.pixels[i]) {
      ++total;
      bad += std::abs(d.pixels[i] - s.disparity.pixels[i]) > 1.0f;
    }
  return 100.0 * bad / total;
}

TEST(TraditionalStereo, RecoversTheSyntheticLayers) {
  const auto scene = sh::make_layered_scene(192, 144, 4);
  for (auto guide : {sh::GuideKind::grey, sh::GuideKind::rgb}) {
    auto c = small_config(scene);
    c.guide = guide;
    sh::TraditionalStereo stereo(c);
    const auto& r = stereo.compute(scene.left, scene.right);
    EXPECT_LT(bad_rate(r.disparity, scene), 3.0);
    // Sub-pixel refinement: the median error on visible pixels is well under a pixel.
    std::vector<float> err;
    for (std::size_t i = 0; i < r.disparity.pixels.size(); ++i)
      if (scene.visible.pixels[i] && !r.occluded.pixels[i])
        err.push_back(std::abs(r.raw_disparity.pixels[i] - scene.disparity.pixels[i]));
    std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
    EXPECT_LT(err[err.size() / 2], 0.3f);
  }
}

TEST(SemiGlobalStereo, RecoversTheSyntheticLayers) {
  const auto scene = sh::make_layered_scene(192, 144, 4);
  auto c = small_config(scene);
  c.aggregation = sh::Aggregation::semiglobal;
  sh::TraditionalStereo stereo(c);
  const auto& r = stereo.compute(scene.left, scene.right);
  EXPECT_LT(bad_rate(r.disparity, scene), 3.0);
}

TEST(TraditionalStereo, LeftRightCheckFindsTheOcclusions) {
  const auto scene = sh::make_layered_scene(192, 144, 5);
  sh::TraditionalStereo stereo(small_config(scene));
  const auto& r = stereo.compute(scene.left, scene.right);
  long occluded_hidden = 0, hidden = 0, occluded_seen = 0, seen = 0;
  for (std::size_t i = 0; i < r.occluded.pixels.size(); ++i) {
    if (scene.visible.pixels[i]) {
      ++seen;
      occluded_seen += r.occluded.pixels[i] != 0;
    } else {
      ++hidden;
      occluded_hidden += r.occluded.pixels[i] != 0;
    }
  }
  ASSERT_GT(hidden, 0);
  EXPECT_GT(double(occluded_hidden) / hidden, 0.6);
  EXPECT_LT(double(occluded_seen) / seen, 0.05);
}

TEST(TraditionalStereo, ThreadedTilesGiveTheSameDisparities) {
  const auto scene = sh::make_layered_scene(192, 144, 6);
  auto c = small_config(scene);
  sh::TraditionalStereo one(c);
  c.threads = 3;
  c.cache_budget = 50000;
  sh::TraditionalStereo many(c);
  ASSERT_GT(many.aggregation().tile_width(), 0);
  ASSERT_LT(many.aggregation().tile_width(), 192);
  const auto& a = one.compute(scene.left, scene.right);
  const auto& b = many.compute(scene.left, scene.right);
  long differ = 0;
  for (std::size_t i = 0; i < a.raw_disparity.pixels.size(); ++i)
    differ += std::abs(a.raw_disparity.pixels[i] - b.raw_disparity.pixels[i]) > 0.01f;
  // Summation order differs between tilings, so near-ties may flip; nothing more.
  EXPECT_LT(differ, 20);
}

TEST(TraditionalStereo, ConfidenceMarksTexturelessPixelsUnstable) {
  auto scene = sh::make_layered_scene(192, 144, 7);
  // A textureless patch in both views, only independent sensor noise on it: no
  // distinct cost minimum.
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> noise(-2, 2);
  for (int y = 40; y < 100; ++y)
    for (int x = 20; x < 80; ++x)
      for (int ch = 0; ch < 3; ++ch) {
        scene.left.at(x, y, ch) = static_cast<uint8_t>(128 + noise(rng));
        scene.right.at(x, y, ch) = static_cast<uint8_t>(128 + noise(rng));
      }
  sh::TraditionalStereo stereo(small_config(scene));
  const auto& r = stereo.compute(scene.left, scene.right);
  long flat = 0, flat_unstable = 0, textured = 0, textured_unstable = 0;
  for (int y = 0; y < 144; ++y)
    for (int x = 0; x < 192; ++x) {
      const bool in_patch = y >= 50 && y < 90 && x >= 30 && x < 70;
      const bool far = y < 30 || y > 110 || x > 120;
      if (in_patch) {
        ++flat;
        flat_unstable += r.unstable.at(x, y) != 0;
      } else if (far) {
        ++textured;
        textured_unstable += r.unstable.at(x, y) != 0;
      }
    }
  EXPECT_GT(double(flat_unstable) / flat, 0.5);
  EXPECT_LT(double(textured_unstable) / textured, 0.3);
}

TEST(StereoConfig, BadValuesNameTheProblem) {
  auto expect_error = [](auto change, const char* needle) {
    sh::StereoConfig c;
    c.width = 320;
    c.height = 240;
    change(c);
    try {
      c.validate();
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const sh::Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error([](auto& c) { c.num_disparities = 50; }, "num-disp");
  expect_error([](auto& c) { c.num_disparities = 512; }, "num-disp");
  expect_error([](auto& c) { c.min_disparity = 300; }, "wider than the image");
  expect_error([](auto& c) { c.min_disparity = -1; }, "min-disp");
  expect_error([](auto& c) { c.census = {8, 7}; }, "census");
  expect_error([](auto& c) { c.census = {11, 7}; }, "census");
  expect_error([](auto& c) { c.radius = 0; }, "radius");
  expect_error([](auto& c) { c.eps = -1; }, "eps");
  expect_error([](auto& c) { c.threads = 0; }, "threads");
  expect_error([](auto& c) { c.width = 0; }, "size");
  expect_error([](auto& c) { c.max_disparity = 32; }, "max-disp");
  expect_error([](auto& c) { c.max_disparity = 321; }, "max-disp");
}

// A window moved and narrowed by set_window() gives what a stereo built for that window
// gives, for the traditional and the constrained stereo, up to the highest window the
// buffers allow and for both census word sizes; going back to the built window gives its
// result again. A window outside the buffers, wider than built or not a multiple of 16
// wide is an error that names the window.
TEST(TraditionalStereo, AMovedWindowMatchesAFixedOne) {
  const auto scene = sh::make_layered_scene(192, 144, 4);
  sh::ImageU8 skin(scene.left.width, scene.left.height, 1);
  for (std::size_t i = 0; i < skin.pixels.size(); ++i) skin.pixels[i] = scene.left.pixels[3 * i];
  for (const sh::CensusWindow census : {sh::CensusWindow{7, 7}, sh::CensusWindow{5, 5}}) {
    // Several column tiles, all at their minimum width whatever the window, so that the
    // moving and the fixed stereo sum alike; and the weighted median's bins.
    auto with = [&](int min, int num, int max) {
      auto c = small_config(scene);
      c.census = census;
      c.min_disparity = min;
      c.num_disparities = num;
      c.max_disparity = max;
      c.cache_budget = 1;
      c.median_radius = 2;
      return c;
    };
    const int num = scene.num_disparities + 16, top = num + 32;  // room to narrow and to move
    const auto moving = with(0, num, top);
    sh::TraditionalStereo traditional(moving);
    sh::ConstrainedStereo constrained(moving);
    const sh::ImageF32 built = traditional.compute(scene.left, scene.right).disparity;
    const sh::ImageF32 built_constrained = constrained.compute(scene.left, scene.right, skin);
    for (const sh::SearchWindow w : {sh::SearchWindow{top - num, num}, sh::SearchWindow{top - num + 16, num - 16},
                                     sh::SearchWindow{0, num - 16}}) {
      SCOPED_TRACE(std::to_string(w.min_disparity) + " " + std::to_string(w.num_disparities));
      const auto fixed = with(w.min_disparity, w.num_disparities, 0);
      sh::TraditionalStereo traditional_fixed(fixed);
      traditional.set_window(w.min_disparity, w.num_disparities);
      const auto& a = traditional.compute(scene.left, scene.right);
      const auto& b = traditional_fixed.compute(scene.left, scene.right);
      EXPECT_EQ(a.disparity.pixels, b.disparity.pixels);
      EXPECT_EQ(a.occluded.pixels, b.occluded.pixels);
      EXPECT_EQ(a.confidence.pixels, b.confidence.pixels);

      sh::ConstrainedStereo constrained_fixed(fixed);
      constrained.set_window(w.min_disparity, w.num_disparities);
      EXPECT_EQ(constrained.compute(scene.left, scene.right, skin).pixels,
                constrained_fixed.compute(scene.left, scene.right, skin).pixels);
    }
    traditional.set_window(0, num);
    EXPECT_EQ(traditional.compute(scene.left, scene.right).disparity.pixels, built.pixels);
    constrained.set_window(0, num);
    EXPECT_EQ(constrained.compute(scene.left, scene.right, skin).pixels, built_constrained.pixels);

    const std::pair<int, int> bad[] = {{-1, 32}, {top - 31, 32}, {0, num + 16}, {0, 24}, {0, 0}};
    for (const auto& [d, width] : bad) {
      try {
        traditional.set_window(d, width);
        ADD_FAILURE() << "accepted window [" << d << ", " << d + width << ")";
      } catch (const sh::Error& e) {
        EXPECT_NE(std::string(e.what()).find("disparity window [" + std::to_string(d)), std::string::npos) << e.what();
      }
    }
  }
  // Without max_disparity the limit is the configured window's top: a window moved down
  // can come back up.
  auto c = small_config(scene);
  c.min_disparity = 16;
  sh::TraditionalStereo stereo(c);
  stereo.set_window(0, c.num_disparities);
  EXPECT_NO_THROW(stereo.set_window(16, c.num_disparities));
  EXPECT_THROW(stereo.set_window(17, c.num_disparities), sh::Error);
}

// What the constrained stereo asks of one pixel: the cost row() gives it, within the
// window or not, and a random match's where the match leaves the image. One census from
// below zero and one above it, over the same pair; every second row transformed.
TEST(CensusCost, OnePixelsCostIsWhatItsRowGives) {
  const int w = 80, h = 12, num = 32;
  std::mt19937 rng(5);
  sh::ImageU8 left(w, h, 1), right(w, h, 1);
  for (sh::ImageU8* im : {&left, &right})
    for (auto& p : im->pixels) p = static_cast<std::uint8_t>(rng() & 0xff);
  sh::ThreadPool pool(1);
  for (const sh::CensusWindow window : {sh::CensusWindow{5, 5}, sh::CensusWindow{9, 7}}) {
    sh::CensusCost low(w, h, window, -8, num, 64, 2), high(w, h, window, 24, num, 64, 2);
    low.compute(left, right, pool);
    high.compute(left, right, pool);
    std::vector<std::uint16_t> row(static_cast<std::size_t>(w) * num);
    for (int y = 0; y < h; y += 2) {
      for (const sh::CensusCost* census : {&low, &high}) {
        census->row(y, 0, 1, w, row.data());
        for (int x = 0; x < w; ++x)
          for (int k = 0; k < num; ++k) {
            const int d = census->min_disparity() + k;
            const std::uint16_t expected = row[static_cast<std::size_t>(x) * num + k];
            ASSERT_EQ(low.cost(x, y, d), expected) << "x " << x << " y " << y << " d " << d;
            ASSERT_EQ(high.cost(x, y, d), expected) << "x " << x << " y " << y << " d " << d;
          }
      }
      for (int x = 0; x < w; ++x) {
        EXPECT_EQ(low.cost(x, y, x + 1), low.invalid_cost());  // left of the right image
        EXPECT_EQ(low.cost(x, y, x - w), low.invalid_cost());  // right of it
      }
    }
  }
}

TEST(DisparityWindow, FollowsTheHandAndFallsBackWithoutOne) {
  sh::StereoConfig c;
  c.width = 640;
  c.height = 480;
  c.min_disparity = 96;
  c.num_disparities = 256;
  c.max_disparity = 548;
  sh::ImageU8 mask(200, 100, 1);
  sh::ImageF32 disparity(200, 100, 1);
  auto hand = [&](sh::DisparityWindow& window, float near, float far, int pixels) {
    std::fill(mask.pixels.begin(), mask.pixels.end(), 0);
    for (int i = 0; i < pixels; ++i) {
      mask.pixels[i] = 255;
      disparity.pixels[i] = far + (near - far) * i / (pixels - 1);
    }
    return window.follow(mask, disparity);
  };
  const sh::SearchWindow configured{96, 256};
  // The hands spread evenly from far to near: their 98th percentile lies 2 % of the
  // spread below near, and the window ends 32 (the default guard) above it.
  sh::DisparityWindow narrow(c, sh::WindowFit::narrow);
  EXPECT_EQ(narrow.configured(), configured);
  EXPECT_EQ(hand(narrow, 150, 100, 5000), (sh::SearchWindow{96, 96}));          // 149 + 32 - 96 = 85: six steps
  EXPECT_EQ(hand(narrow, 300, 200, 5000), (sh::SearchWindow{96, 240}));         // 298 + 32 - 96 = 234
  EXPECT_EQ(hand(narrow, 380, 250, 5000), (sh::SearchWindow{153, 256}));        // 377 + 32: wider than 256, slides
  EXPECT_EQ(hand(narrow, 700, 400, 5000), (sh::SearchWindow{548 - 256, 256}));  // nearer than the buffers allow
  hand(narrow, 300, 200, 5000);                                                 // again, for its far end
  EXPECT_EQ(narrow.hand_floor(), 201);                // its 2nd percentile: the 100th pixel, at 201.98
  EXPECT_EQ(hand(narrow, 340, 200, 10), configured);  // too few pixels to be a hand
  EXPECT_EQ(narrow.hand_floor(), -1);
  EXPECT_EQ(hand(narrow, 90, 60, 5000), (sh::SearchWindow{96, 32}));  // behind the window: its bottom
  EXPECT_EQ(hand(narrow, 60, 40, 5000), (sh::SearchWindow{96, 16}));  // at least one step
  sh::DisparityWindow unguarded(c, sh::WindowFit::narrow, 0);
  EXPECT_EQ(hand(unguarded, 300, 200, 5000), (sh::SearchWindow{96, 208}));  // 298 - 96 = 202

  sh::DisparityWindow slide(c, sh::WindowFit::slide), slide64(c, sh::WindowFit::slide, 64);
  EXPECT_EQ(hand(slide, 250, 150, 5000), configured);  // well inside
  EXPECT_EQ(hand(slide, 340, 200, 5000), (sh::SearchWindow{337 + 32 - 256, 256}));
  EXPECT_EQ(hand(slide64, 340, 200, 5000), (sh::SearchWindow{337 + 64 - 256, 256}));
  EXPECT_EQ(hand(slide, 700, 400, 5000), (sh::SearchWindow{548 - 256, 256}));
  EXPECT_EQ(hand(slide, 340, 200, 10), configured);

  sh::ImageU8 other(100, 100, 1);
  EXPECT_THROW(narrow.follow(other, disparity), sh::Error);
  try {
    sh::DisparityWindow{c, sh::WindowFit::narrow, -1};
    ADD_FAILURE() << "accepted a negative guard";
  } catch (const sh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("guard"), std::string::npos) << e.what();
  }
  c.max_disparity = 300;  // below the configured window's top
  EXPECT_THROW((sh::DisparityWindow{c, sh::WindowFit::slide}), sh::Error);
}

// Counts the pixels of `a` and `b` inside `inner` that differ by more than 0.01 px.
long differing(const sh::ImageF32& a, const sh::ImageF32& b, const sh::Rect& inner) {
  long n = 0;
  for (int y = inner.y0; y < inner.y1; ++y)
    for (int x = inner.x0; x < inner.x1; ++x) n += std::abs(a.at(x, y) - b.at(x, y)) > 0.01f;
  return n;
}

bool inside(const sh::Rect& r, int x, int y) {
  return x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1;
}

// `region` without `margin` px along each side that lies inside the image.
sh::Rect away_from_edges(const sh::Rect& region, int margin, int width, int height) {
  return {region.x0 > 0 ? region.x0 + margin : 0, region.y0 > 0 ? region.y0 + margin : 0,
          region.x1 < width ? region.x1 - margin : width, region.y1 < height ? region.y1 - margin : height};
}

// A region matches as the whole image does, away from its edges: the filter's reach,
// where it sees fewer costs, and the window's width, where the right view's winners
// miss their candidates outside the region (and the left-right check may differ). Every
// pixel of it that has a match gets a disparity; outside it every output is invalid,
// also when the last frame matched there.
void expect_region_matches_whole_image(int threads) {
  const auto scene = sh::make_layered_scene(192, 144, 4);
  sh::ImageU8 skin(scene.left.width, scene.left.height, 1);
  for (std::size_t i = 0; i < skin.pixels.size(); ++i) skin.pixels[i] = scene.left.pixels[3 * i];
  for (const sh::Rect region : {sh::Rect{37, 29, 151, 110}, sh::Rect{0, 0, 97, 144}, sh::Rect{60, 71, 192, 144}})
    for (const int subsample : {1, 2}) {
      auto c = small_config(scene);
      c.subsample = subsample;
      c.threads = threads;
      c.cache_budget = 50000;  // several tiles
      const int reach = 2 * c.radius + c.census.width / 2 + 1;
      const sh::Rect inner = away_from_edges(region, reach + c.num_disparities, 192, 144);
      sh::TraditionalStereo whole(c), part(c);
      ASSERT_LT(part.aggregation().tile_width(), 192 / subsample);
      const auto& a = whole.compute(scene.left, scene.right);
      part.compute(scene.left, scene.right);
      part.set_region(region);
      const auto& b = part.compute(scene.left, scene.right);
      const std::string where = "subsample " + std::to_string(subsample) + " region x0 " + std::to_string(region.x0);
      EXPECT_LT(differing(a.raw_disparity, b.raw_disparity, inner), 10) << where;
      EXPECT_LT(differing(a.disparity, b.disparity, inner), 10) << where;
      long unmatched_inside = 0, valid_outside = 0;
      for (int y = 0; y < 144; ++y)
        for (int x = 0; x < 192; ++x) {
          if (inside(region, x, y)) {
            unmatched_inside += x >= c.min_disparity && b.raw_disparity.at(x, y) < 0;
            continue;
          }
          valid_outside += b.disparity.at(x, y) >= 0 || b.raw_disparity.at(x, y) >= 0 || !b.occluded.at(x, y) ||
                           !b.unstable.at(x, y) || b.confidence.at(x, y) != 0;
        }
      EXPECT_EQ(unmatched_inside, 0) << where;
      EXPECT_EQ(valid_outside, 0) << where;

      sh::ConstrainedStereo constrained_whole(c), constrained_part(c);
      constrained_whole.compute(scene.left, scene.right, skin);
      constrained_part.compute(scene.left, scene.right, skin);
      constrained_part.set_region(region);
      constrained_part.compute(scene.left, scene.right, skin);
      EXPECT_LT(differing(constrained_whole.disparity(), constrained_part.disparity(), inner), 10) << where;
      EXPECT_LT(differing(constrained_whole.skin_disparity(), constrained_part.skin_disparity(), inner), 10) << where;
      long wrong = 0;
      for (int y = 0; y < 144; ++y)
        for (int x = 0; x < 192; ++x) {
          const float d = constrained_part.disparity().at(x, y), dn = constrained_part.skin_disparity().at(x, y);
          if (inside(region, x, y))
            wrong += x >= c.min_disparity && (d < 0 || dn < 0);
          else
            wrong += d != -1 || dn != -1;
        }
      EXPECT_EQ(wrong, 0) << where;

      // Back to the whole image: the same bytes as a stereo that never had a region.
      part.set_region(sh::Rect::whole(192, 144));
      EXPECT_EQ(part.compute(scene.left, scene.right).disparity.pixels, a.disparity.pixels) << where;
    }
}

TEST(TraditionalStereo, ARegionMatchesAsTheWholeImageInsideIt) {
  expect_region_matches_whole_image(1);
}
TEST(TraditionalStereo, ThreadedRegionMatchesAsTheWholeImageInsideIt) {
  expect_region_matches_whole_image(3);
}

// Rows of `r` whose occluded run at the region's left or right edge (inside the image)
// starts there; `filled` counts that runs' pixels with a disparity.
int runs_at_cut_edges(const sh::StereoResult& r, const sh::Rect& region, int* filled) {
  const int width = r.occluded.width;
  int runs = 0;
  *filled = 0;
  for (int y = region.y0; y < region.y1; ++y) {
    if (region.x0 > 0)
      for (int x = region.x0; x < region.x1 && r.occluded.at(x, y); ++x) {
        runs += x == region.x0;
        *filled += r.disparity.at(x, y) >= 0;
      }
    if (region.x1 < width)
      for (int x = region.x1 - 1; x >= region.x0 && r.occluded.at(x, y); --x) {
        runs += x == region.x1 - 1;
        *filled += r.disparity.at(x, y) >= 0;
      }
  }
  return runs;
}

// Hole filling gives an occlusion the farther of its two sides; where the region cuts
// one side off, the run stays invalid instead of taking the nearer side. Runs that it
// does not cut are filled as on the whole image, and a region that starts left of the
// minimum disparity (where every pixel is occluded) cuts nothing off.
TEST(TraditionalStereo, AnOcclusionCutByTheRegionStaysInvalid) {
  const auto scene = sh::make_layered_scene(192, 144, 5);
  auto c = small_config(scene);
  c.min_disparity = 2;  // the scene's farthest layer lies at 3 px
  sh::TraditionalStereo whole(c), part(c);
  const auto& a = whole.compute(scene.left, scene.right);
  const int margin = 2 * c.radius + c.census.width / 2 + 1 + c.num_disparities;
  for (const bool left : {true, false}) {
    // The cut with the most occluded runs at it.
    sh::Rect region, best;
    int most = 0, filled = 0;
    for (int cut = 60; cut < 180; cut += 3) {
      region = left ? sh::Rect{cut, 0, 192, 144} : sh::Rect{0, 0, cut, 144};
      part.set_region(region);
      const int runs = runs_at_cut_edges(part.compute(scene.left, scene.right), region, &filled);
      EXPECT_EQ(filled, 0) << "cut at " << cut;
      if (runs > most) {
        most = runs;
        best = region;
      }
    }
    // Occlusions lie left of nearer things, so a cut on the right finds few.
    EXPECT_GT(most, left ? 5 : 1) << (left ? "left" : "right");
    // Occluded pixels well inside are filled, as on the whole image.
    part.set_region(best);
    const auto& b = part.compute(scene.left, scene.right);
    const sh::Rect inner = away_from_edges(best, margin, 192, 144);
    long occluded_inside = 0;
    for (int y = 0; y < 144; ++y)
      for (int x = std::max(inner.x0, c.min_disparity); x < inner.x1; ++x) occluded_inside += b.occluded.at(x, y) != 0;
    EXPECT_GT(occluded_inside, 10) << (left ? "left" : "right");
    EXPECT_LT(differing(a.disparity, b.disparity, inner), 10) << (left ? "left" : "right");
  }
  const sh::Rect from_min{c.min_disparity - 1, 0, 192, 144};
  part.set_region(from_min);
  EXPECT_LT(differing(a.disparity, part.compute(scene.left, scene.right).disparity, from_min), 10);
}

TEST(TraditionalStereo, ABadRegionIsAnError) {
  const auto scene = sh::make_layered_scene(192, 144, 4);
  sh::TraditionalStereo stereo(small_config(scene));
  for (const sh::Rect bad :
       {sh::Rect{10, 10, 10, 50}, sh::Rect{-1, 0, 50, 50}, sh::Rect{0, 0, 193, 144}, sh::Rect{0, 100, 50, 145}}) {
    try {
      stereo.set_region(bad);
      ADD_FAILURE() << "accepted [" << bad.x0 << ", " << bad.x1 << ") x [" << bad.y0 << ", " << bad.y1 << ")";
    } catch (const sh::Error& e) {
      EXPECT_NE(std::string(e.what()).find("region"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(stereo.region(), sh::Rect::whole(192, 144));
}

TEST(TraditionalStereo, WrongInputSizeIsAnError) {
  sh::StereoConfig c;
  c.width = 64;
  c.height = 48;
  c.num_disparities = 16;
  sh::TraditionalStereo stereo(c);
  sh::ImageU8 a(64, 48, 3), b(65, 48, 3);
  EXPECT_THROW(stereo.compute(a, b), sh::Error);
  sh::ImageU8 grey(64, 48, 1);
  EXPECT_THROW(stereo.compute(a, grey), sh::Error);
}

}  // namespace

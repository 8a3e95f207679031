// The hand pipeline on small synthetic frames: the stereo region that follows the hand,
// and the pulls it hands to the constrained stereo; the user's profile file.
#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "expect_error.hpp"
#include "face_and_hand.hpp"
#include "pipeline/hand_pipeline.hpp"
#include "pipeline/user_profile.hpp"
#include "quarter_rig.hpp"
#include "synth/synth_source.hpp"

namespace {

namespace synth = sh::synth;
using sh::track::Handedness;

// The next frame's stereo matches the hand's box grown by the margin; the whole image
// when there is no hand or when the hand comes within region_edge of an edge of the
// region that is not the image's.
TEST(HandPipeline, TheStereoRegionFollowsTheHand) {
  synth::SynthOptions o;
  o.rig.width = 320;
  o.rig.height = 240;
  o.rig.fx = o.rig.fy = 411.4f;
  o.rig.cx = 159.2f;
  o.rig.cy = 125.2f;
  sh::StereoConfig c;
  c.width = 320;
  c.height = 240;
  c.min_disparity = 16;
  c.num_disparities = 64;
  const int m = sh::HandPipeline::region_margin, e = sh::HandPipeline::region_edge;
  ASSERT_LT(e, m);
  const sh::Rect whole = sh::Rect::whole(320, 240);
  const sh::ImageF32 disparity(320, 240, 1, 40.0f);
  auto hand = [](const sh::Rect& box) {
    sh::ImageU8 mask(320, 240);
    for (int y = box.y0; y < box.y1; ++y)
      for (int x = box.x0; x < box.x1; ++x) mask.at(x, y) = 255;
    return mask;
  };
  const sh::Rect box{140, 100, 180, 140};
  const sh::Rect grown{box.x0 - m, box.y0 - m, box.x1 + m, box.y1 + m};
  for (const auto kind : {sh::StereoKind::constrained, sh::StereoKind::traditional}) {
    sh::HandPipeline pipeline(o.rig, c, kind, sh::SkinModel::generic(), {});
    EXPECT_EQ(pipeline.stereo_region(), whole);
    pipeline.follow_hand(hand(box), disparity);
    EXPECT_EQ(pipeline.stereo_region(), grown);
    // Moving by up to margin - edge keeps to a region; coming nearer than `edge` to any of
    // the four sides gives the whole image.
    const int step = m - e;
    for (const sh::Rect moved :
         {sh::Rect{box.x0 - step, box.y0, box.x1, box.y1}, sh::Rect{box.x0, box.y0 - step, box.x1, box.y1},
          sh::Rect{box.x0, box.y0, box.x1 + step, box.y1}, sh::Rect{box.x0, box.y0, box.x1, box.y1 + step}}) {
      pipeline.follow_hand(hand(box), disparity);
      pipeline.follow_hand(hand(moved), disparity);
      EXPECT_NE(pipeline.stereo_region(), whole) << moved.x0 << " " << moved.y0 << " " << moved.x1 << " " << moved.y1;
    }
    for (const sh::Rect moved :
         {sh::Rect{box.x0 - step - 1, box.y0, box.x1, box.y1}, sh::Rect{box.x0, box.y0 - step - 1, box.x1, box.y1},
          sh::Rect{box.x0, box.y0, box.x1 + step + 1, box.y1}, sh::Rect{box.x0, box.y0, box.x1, box.y1 + step + 1}}) {
      pipeline.follow_hand(hand(box), disparity);
      pipeline.follow_hand(hand(moved), disparity);
      EXPECT_EQ(pipeline.stereo_region(), whole) << moved.x0 << " " << moved.y0 << " " << moved.x1 << " " << moved.y1;
    }
    pipeline.follow_hand(hand({290, 210, 310, 230}), disparity);  // clamped to the image
    EXPECT_EQ(pipeline.stereo_region(), (sh::Rect{290 - m, 210 - m, 320, 240}));
    pipeline.follow_hand(hand({300, 220, 320, 240}), disparity);  // at the image's edge: not cut
    EXPECT_EQ(pipeline.stereo_region(), (sh::Rect{300 - m, 220 - m, 320, 240}));
    pipeline.follow_hand(sh::ImageU8(320, 240), disparity);  // no hand
    EXPECT_EQ(pipeline.stereo_region(), whole);
  }
}

// A hand in front of a face; the hand leaves and the segmenter falls to the face: it
// doubts it, and every look_around_every frames the next frame matches the whole image
// over the configured window. Following the hand itself it never does.
TEST(HandPipeline, LooksAtTheWholeImageWhileItDoubtsTheRegionItFollows) {
  const sh::StereoRig rig = sh::test::quarter_rig();
  sh::StereoConfig c = sh::test::stereo_config(rig, 96);  // the hand's window is narrower
  c.min_disparity = 0;
  sh::HandPipeline pipeline(rig, c, sh::StereoKind::constrained, sh::SkinModel::generic(), {});
  sh::test::FaceAndHand scene(rig);
  const auto frame = [&] {
    pipeline.skin(scene.left);
    const sh::ImageU8& mask = pipeline.segment(scene.disparity);
    pipeline.follow_hand(mask, scene.disparity);
  };
  const sh::Rect whole = sh::Rect::whole(rig.width, rig.height);
  const sh::SearchWindow configured{c.min_disparity, c.num_disparities};
  for (int i = 0; i < 2 * sh::HandPipeline::look_around_every; ++i) {
    frame();
    ASSERT_TRUE(pipeline.segmenter().found());
    ASSERT_NEAR(pipeline.segmenter().hand_depth_mm(), 550, 5);
    ASSERT_NE(pipeline.stereo_region(), whole) << i;
  }
  EXPECT_FALSE(pipeline.segmenter().doubtful());
  scene.hand(false);  // the hand leaves
  frame();
  EXPECT_FALSE(pipeline.segmenter().found());
  // Each frame from the start on the face counts.
  const int every = sh::HandPipeline::look_around_every;
  for (int i = 1; i <= 2 * every; ++i) {
    frame();
    ASSERT_NEAR(pipeline.segmenter().hand_depth_mm(), 1000, 5);
    ASSERT_TRUE(pipeline.segmenter().doubtful());
    const bool looks = pipeline.stereo_region() == whole && pipeline.search_window() == configured;
    EXPECT_EQ(looks, i % every == 0) << i;
  }
  scene.hand(true);  // and comes back
  for (int i = 0; i < sh::HandPipeline::look_around_every; ++i) frame();
  EXPECT_NEAR(pipeline.segmenter().hand_depth_mm(), 550, 5);
  EXPECT_FALSE(pipeline.segmenter().doubtful());
}

// The pipeline hands its pulls to the constrained stereo: without them the
// disparities differ.
TEST(HandPipeline, PassesThePullsToTheConstrainedStereo) {
  synth::SynthOptions o;
  o.background = synth::Background::b2;
  o.rig = sh::test::quarter_rig();
  o.frames = 1;
  synth::SynthSource source(o);
  const sh::StereoFrame* f = source.next();
  sh::StereoConfig c;
  c.width = 160;
  c.height = 120;
  c.min_disparity = 16;
  c.num_disparities = 64;
  sh::HandPipeline paper(o.rig, c, sh::StereoKind::constrained, sh::SkinModel::generic(), {});
  sh::HandPipeline free(o.rig, c, sh::StereoKind::constrained, sh::SkinModel::generic(), {}, Handedness::left,
                        {.alpha = 0.0f, .beta = 0.0f, .hold = 0.0f});
  paper.skin(f->left);
  free.skin(f->left);
  const sh::ImageF32& a = paper.disparity(f->left, f->right);
  const sh::ImageF32& b = free.disparity(f->left, f->right);
  int differ = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) differ += a.pixels[i] != b.pixels[i];
  EXPECT_GT(differ, 100);
}

// A profile round-trips exactly; every malformed file is refused with its fault named.
TEST(UserProfile, RoundTripsAndRefusesMalformedFiles) {
  const std::string path = (std::filesystem::temp_directory_path() / "stereohand-profile-test.bin").string();
  sh::UserProfile p{sh::SkinModel::generic(), {}};
  p.hand.scale = 0.93f;
  p.hand.proportions[sh::track::bone_param(3, 0)] = 0.05f;
  p.hand.proportions[sh::track::thumb_base_x] = -2.5f;
  sh::save_profile(path, p);
  const sh::UserProfile q = sh::load_profile(path);
  EXPECT_EQ(q.skin.table(), p.skin.table());
  EXPECT_EQ(q.hand.scale, p.hand.scale);
  EXPECT_EQ(q.hand.proportions, p.hand.proportions);
  EXPECT_NE(sh::describe_hand(q.hand).find("size 0.930"), std::string::npos) << sh::describe_hand(q.hand);

  std::ifstream in(path, std::ios::binary);
  const std::string good((std::istreambuf_iterator<char>(in)), {});
  auto with = [&](std::string bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
    return [path] { sh::load_profile(path); };
  };
  expect_error(with(good.substr(0, good.size() - 7)), "wrong size");
  expect_error(with("not a profile at all, not at all"), "not a stereohand profile");
  std::string version = good;
  version[8] = 9;
  expect_error(with(version), "version 9");
  std::string flipped = good;
  flipped[100] ^= 1;
  expect_error(with(flipped), "checksum");
  sh::UserProfile wild = p;
  wild.hand.proportions[0] = 0.9f;  // beyond the tracker's range, checksum intact
  sh::save_profile(path, wild);
  expect_error([&] { sh::load_profile(path); }, "out of range");
  std::filesystem::remove(path);
  expect_error([&] { sh::load_profile(path); }, "cannot be opened");
}

}  // namespace

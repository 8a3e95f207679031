// The camera sources on scripted devices: the side-by-side split, timestamp pairing and
// its drops, sequence gaps, a camera that goes away and comes back; and the V4L2 device's
// errors on paths that are no capture devices.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

#include "expect_error.hpp"
#include "fake_camera.hpp"
#include "platform/stereo_capture.hpp"
#include "platform/v4l2_device.hpp"

namespace {

using sh::CameraState;
using sh::platform::CaptureOptions;
using sh::platform::PairedSource;
using sh::platform::SideBySideSource;
using sh::test::FakeCamera;
using Kind = FakeCamera::Kind;
using namespace std::chrono_literals;

constexpr std::int64_t kMs = 1'000'000;

CaptureOptions quick_options() {
  CaptureOptions o;
  o.stall_timeout = 30ms;
  o.first_backoff = 5ms;
  o.max_backoff = 20ms;
  return o;
}

TEST(SideBySideSource, SplitsTheFrameIntoItsHalves) {
  SideBySideSource source(std::make_unique<FakeCamera>("sbs", 64, 8), quick_options());
  ASSERT_EQ(source.width(), 32);
  ASSERT_EQ(source.height(), 8);
  const sh::StereoFrame* f = source.next();
  ASSERT_NE(f, nullptr);
  EXPECT_FALSE(f->stale);
  EXPECT_EQ(f->index, 0);
  EXPECT_EQ(f->left.channels, 3);
  for (std::uint8_t v : f->left.pixels) ASSERT_EQ(v, 255);  // white in the left half
  for (std::uint8_t v : f->right.pixels) ASSERT_EQ(v, 0);   // black in the right
  EXPECT_EQ(source.next()->index, 1);
}

TEST(SideBySideSource, CountsSequenceGapsAsCameraDrops) {
  auto camera = std::make_unique<FakeCamera>("sbs", 16, 2);
  camera->script = {{Kind::frame, 0, 10}, {Kind::frame, 33 * kMs, 11}, {Kind::frame, 133 * kMs, 14}};
  SideBySideSource source(std::move(camera), quick_options());
  for (int i = 0; i < 3; ++i) source.next();
  EXPECT_EQ(source.counters().dropped_camera, 2u);
  EXPECT_EQ(source.counters().frames, 3u);
}

TEST(SideBySideSource, ReportsACorruptBufferAndGoesOn) {
  auto camera = std::make_unique<FakeCamera>("sbs", 16, 2);
  camera->script = {{Kind::corrupt, 0, 0}, {Kind::frame, 33 * kMs, 1}};
  SideBySideSource source(std::move(camera), quick_options());
  const sh::StereoFrame* f = source.next();
  EXPECT_FALSE(f->stale);
  EXPECT_EQ(f->timestamp_ns, 33 * kMs);
  EXPECT_EQ(source.counters().corrupt, 1u);
}

TEST(SideBySideSource, ACorruptBufferIsNoCameraDropToo) {
  auto camera = std::make_unique<FakeCamera>("sbs", 16, 2);
  camera->script = {{Kind::frame, 0, 0}, {Kind::corrupt, 33 * kMs, 1}, {Kind::frame, 67 * kMs, 2}};
  SideBySideSource source(std::move(camera), quick_options());
  source.next();
  source.next();
  EXPECT_EQ(source.counters().corrupt, 1u);
  EXPECT_EQ(source.counters().dropped_camera, 0u);
}

TEST(SideBySideSource, ALostCameraGivesStaleFramesAndIsReopened) {
  auto owned = std::make_unique<FakeCamera>("/dev/video9", 16, 2);
  FakeCamera& camera = *owned;
  camera.script = {{Kind::frame, 0, 0}, {Kind::lost, 0, 0}};
  SideBySideSource source(std::move(owned), quick_options());
  EXPECT_FALSE(source.next()->stale);
  camera.failing_opens = 3;  // unplugged for longer than one stall
  camera.script.push_back({Kind::silent, 0, 0});
  const sh::StereoFrame* f = source.next();
  EXPECT_TRUE(f->stale);
  EXPECT_EQ(f->index, 0);  // the last frame again
  EXPECT_NE(source.status().find("/dev/video9"), std::string::npos) << source.status();
  EXPECT_NE(source.status().find("camera lost"), std::string::npos) << source.status();
  EXPECT_EQ(source.counters().lost, 1u);
  // Tries at 5, 10 and 20 ms fail; the next, at 40 ms, succeeds.
  camera.script.clear();
  for (int i = 0; i < 10 && source.next()->stale; ++i) {
  }
  EXPECT_FALSE(source.next()->stale);
  EXPECT_EQ(source.counters().reopens, 1u);
  EXPECT_EQ(camera.opens, 5);
  EXPECT_TRUE(source.status().empty()) << source.status();
  EXPECT_NE(source.last_trouble().find("/dev/video9: cannot open"), std::string::npos) << source.last_trouble();
}

// The health the link's status carries: stalled while the camera is silent, lost until it
// is reopened, then streaming without trouble.
TEST(SideBySideSource, ReportsTheCamerasHealth) {
  auto owned = std::make_unique<FakeCamera>("/dev/video9", 16, 2);
  FakeCamera& camera = *owned;
  camera.script = {{Kind::frame, 0, 0}, {Kind::silent, 0, 0}, {Kind::lost, 0, 0}};
  SideBySideSource source(std::move(owned), quick_options());
  EXPECT_FALSE(source.next()->stale);
  EXPECT_EQ(source.health().camera, CameraState::streaming);
  EXPECT_TRUE(source.health().trouble.empty());
  EXPECT_TRUE(source.next()->stale);
  EXPECT_EQ(source.health().camera, CameraState::stalled);
  EXPECT_EQ(source.health().trouble, "no fresh frame in 0.03 s");
  camera.failing_opens = 1000;
  EXPECT_TRUE(source.next()->stale);
  sh::SourceHealth h = source.health();
  EXPECT_EQ(h.camera, CameraState::lost);
  EXPECT_EQ(h.losses, 1u);
  EXPECT_EQ(h.reopens, 0u);
  EXPECT_EQ(h.trouble, source.status());
  EXPECT_TRUE(h.trouble.starts_with("camera lost: /dev/video9")) << h.trouble;
  camera.failing_opens = 0;
  for (int i = 0; i < 10 && source.next()->stale; ++i) {
  }
  h = source.health();
  EXPECT_EQ(h.camera, CameraState::streaming);
  EXPECT_EQ(h.losses, 1u);
  EXPECT_EQ(h.reopens, 1u);
  EXPECT_TRUE(h.trouble.empty()) << h.trouble;
}

// The frame watchdog: a camera that stays open but sends nothing is closed and reopened.
TEST(SideBySideSource, ReopensACameraSilentPastTheSilenceTimeout) {
  auto owned = std::make_unique<FakeCamera>("/dev/video9", 16, 2);
  FakeCamera& camera = *owned;
  camera.script = {{Kind::frame, 0, 0}};
  for (int i = 0; i < 20; ++i) camera.script.push_back({Kind::silent, 0, 0});
  CaptureOptions options = quick_options();
  options.silence_timeout = 100ms;
  SideBySideSource source(std::move(owned), options);
  EXPECT_FALSE(source.next()->stale);
  int stale = 0;
  for (int i = 0; i < 20 && source.counters().lost == 0; ++i) stale += source.next()->stale;
  ASSERT_EQ(source.counters().lost, 1u);
  EXPECT_GE(stale, 3);  // 100 ms of silence in 30 ms waits
  EXPECT_NE(source.last_trouble().find("/dev/video9 gave no good frame in 0.1 s"), std::string::npos)
      << source.last_trouble();
  camera.script.clear();
  for (int i = 0; i < 20 && source.next()->stale; ++i) {
  }
  EXPECT_EQ(source.counters().reopens, 1u);
  EXPECT_EQ(camera.opens, 2);
}

TEST(SideBySideSource, RejectsAWidthThatDoesNotSplit) {
  expect_error([&] { SideBySideSource(std::make_unique<FakeCamera>("odd", 18, 2)); }, "does not split");
}

TEST(SideBySideSource, HandsFreshFramesToTheCorrection) {
  struct Count : sh::platform::FrameCorrection {
    int calls = 0;
    void apply(sh::StereoFrame&) override { ++calls; }
  } count;
  SideBySideSource source(std::make_unique<FakeCamera>("sbs", 16, 2), quick_options());
  source.set_correction(&count);
  source.next();
  source.next();
  EXPECT_EQ(count.calls, 2);
}

// A side-by-side frame, white on the left and black on the right, as a JPEG.
std::vector<std::uint8_t> side_by_side_jpeg(int width, int height) {
  std::vector<std::uint8_t> rgb(std::size_t(width) * height * 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c) rgb[(std::size_t(y) * width + x) * 3 + c] = x < width / 2 ? 255 : 0;
  return sh::test::jpeg_of(std::move(rgb), width, height, 95);
}

TEST(SideBySideSource, DecodesMjpegAndSplitsIt) {
  SideBySideSource source(
      std::make_unique<FakeCamera>("mjpeg", 64, 16, sh::platform::kMjpeg, side_by_side_jpeg(64, 16)), quick_options());
  const sh::StereoFrame* f = source.next();
  ASSERT_FALSE(f->stale) << source.last_trouble();
  // Away from the edge between the halves, where the DCT rings.
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 24; ++x) {
      ASSERT_GE(f->left.at(x, y, 1), 250) << x << "," << y;
      ASSERT_LE(f->right.at(x + 8, y, 1), 5) << x << "," << y;
    }
}

TEST(SideBySideSource, ACorruptJpegIsCountedAndSkipped) {
  std::vector<std::uint8_t> garbage(300, 0x5a);
  SideBySideSource source(std::make_unique<FakeCamera>("mjpeg", 64, 16, sh::platform::kMjpeg, garbage),
                          quick_options());
  EXPECT_TRUE(source.next()->stale);
  EXPECT_GT(source.counters().corrupt, 0u);
  EXPECT_NE(source.last_trouble().find("no JPEG header"), std::string::npos) << source.last_trouble();
  auto wrong_size = side_by_side_jpeg(32, 16);
  SideBySideSource other(std::make_unique<FakeCamera>("mjpeg", 64, 16, sh::platform::kMjpeg, wrong_size),
                         quick_options());
  EXPECT_TRUE(other.next()->stale);
  EXPECT_NE(other.last_trouble().find("a JPEG of 32x16 in a 64x16 stream"), std::string::npos) << other.last_trouble();
}

TEST(PairedSource, PairsWithinHalfAPeriodAndDropsTheRest) {
  auto left = std::make_unique<FakeCamera>("left", 8, 2, 235);
  auto right = std::make_unique<FakeCamera>("right", 8, 2, 16, 16);
  // 30 fps: the tolerance is 16.7 ms. Right misses left's second frame; left misses
  // right's fourth.
  left->script = {{Kind::frame, 0, 0}, {Kind::frame, 33 * kMs, 1}, {Kind::frame, 67 * kMs, 2}};
  right->script = {
      {Kind::frame, 5 * kMs, 0}, {Kind::frame, 72 * kMs, 2}, {Kind::frame, 110 * kMs, 3}, {Kind::frame, 133 * kMs, 4}};
  left->script.push_back({Kind::frame, 135 * kMs, 4});
  PairedSource source(std::move(left), std::move(right), quick_options());
  const std::int64_t expected[] = {0, 67 * kMs, 135 * kMs};
  for (std::int64_t t : expected) {
    const sh::StereoFrame* f = source.next();
    ASSERT_FALSE(f->stale);
    EXPECT_EQ(f->timestamp_ns, t);
  }
  EXPECT_EQ(source.counters().dropped_pairing, 2u);  // left at 33 ms, right at 110 ms
  EXPECT_EQ(source.counters().dropped_camera, 2u);   // right's sequence 1, left's 3
  const sh::StereoFrame* f = source.next();
  EXPECT_EQ(f->left.at(0, 0), 255);
  EXPECT_EQ(f->right.at(0, 0), 0);
}

TEST(PairedSource, RejectsCamerasOfDifferentSizes) {
  expect_error([&] { PairedSource(std::make_unique<FakeCamera>("a", 8, 2), std::make_unique<FakeCamera>("b", 16, 2)); },
               "differ in size");
}

TEST(PairedSource, ALostRightCameraGivesStaleFrames) {
  auto owned = std::make_unique<FakeCamera>("/dev/video2", 8, 2);
  FakeCamera& right = *owned;
  right.script = {{Kind::frame, 0, 0}, {Kind::lost, 0, 0}};
  PairedSource source(std::make_unique<FakeCamera>("/dev/video0", 8, 2), std::move(owned), quick_options());
  right.failing_opens = 1000;  // gone for good
  EXPECT_FALSE(source.next()->stale);
  EXPECT_TRUE(source.next()->stale);
  EXPECT_NE(source.status().find("/dev/video2"), std::string::npos) << source.status();
}

TEST(V4l2Device, NullIsNoV4l2Device) {
  sh::platform::V4l2Device d({.path = "/dev/null"});
  expect_error([&] { d.open(); }, "/dev/null is not a V4L2 device");
}

TEST(V4l2Device, ARegularFileIsNoCaptureDevice) {
  const auto path = std::filesystem::temp_directory_path() / "stereohand-not-a-camera";
  std::ofstream(path) << "frames\n";
  sh::platform::V4l2Device d({.path = path.string()});
  expect_error([&] { d.open(); }, "not a character device");
  std::filesystem::remove(path);
}

TEST(V4l2Device, AMissingPathIsNamed) {
  sh::platform::V4l2Device d({.path = "/dev/stereohand-no-such-camera"});
  expect_error([&] { d.open(); }, "/dev/stereohand-no-such-camera: cannot open");
}

TEST(V4l2Device, FindsOnlyVideoNodesInNumericOrder) {
  const auto dir = std::filesystem::temp_directory_path() / "stereohand-fake-dev";
  std::filesystem::create_directories(dir);
  for (const char* n : {"video10", "video2", "videox", "vbi0"}) std::ofstream(dir / n);
  const auto found = sh::platform::video_device_paths(dir.string());
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0], (dir / "video2").string());
  EXPECT_EQ(found[1], (dir / "video10").string());
  std::filesystem::remove_all(dir);
}

}  // namespace

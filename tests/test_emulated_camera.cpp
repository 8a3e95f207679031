// The emulated camera: frames at its rate from a few buffers, its fault schedule, and the
// emulated sources built on it, through the real capture sources.
#include <gtest/gtest.h>

#include <memory>
#include <thread>

#include "expect_error.hpp"
#include "platform/emulated_source.hpp"
#include "quarter_rig.hpp"

namespace {

using sh::platform::CapturedBuffer;
using sh::platform::Dequeued;
using sh::platform::EmulatedCamera;
using sh::platform::EmulatedStream;
using sh::platform::parse_fault;
using namespace std::chrono_literals;

constexpr double kFps = 50;
constexpr std::int64_t kPeriodNs = 20'000'000;

// Three 4x2 YUYV frames whose bytes are their index, for each of `views` cameras.
std::shared_ptr<EmulatedStream> numbered_stream(std::vector<const char*> faults, int views = 1) {
  auto stream = std::make_shared<EmulatedStream>();
  stream->format = {sh::platform::kYuyv, 4, 2, 8, kFps, "emulated", "emulated camera"};
  stream->views.resize(static_cast<std::size_t>(views));
  for (auto& view : stream->views) {
    for (std::uint8_t i = 0; i < 3; ++i) view.scene.emplace_back(16, i);
    view.away.emplace_back(16, 200);
  }
  for (const char* f : faults) stream->faults.push_back(parse_fault(f));
  return stream;
}

struct Read {
  Dequeued result;
  CapturedBuffer buffer;
};

Read read(EmulatedCamera& camera) {
  Read r{};
  r.result = camera.dequeue(500ms, r.buffer);
  if (r.result == Dequeued::frame) camera.requeue(r.buffer);
  return r;
}

TEST(EmulatedCamera, ServesFramesAtItsRateStampedOnTheMonotonicClock) {
  EmulatedCamera camera(numbered_stream({}), 0, "emulated", {});
  camera.open();
  constexpr std::uint8_t kForwardAndBack[] = {0, 1, 2, 1, 0};
  std::int64_t first = 0;
  for (std::uint32_t i = 0; i < 5; ++i) {
    const Read r = read(camera);
    ASSERT_EQ(r.result, Dequeued::frame);
    EXPECT_EQ(r.buffer.sequence, i);
    EXPECT_EQ(r.buffer.bytes, 16u);
    EXPECT_EQ(r.buffer.data[0], kForwardAndBack[i]);
    if (i == 0) first = r.buffer.timestamp_ns;
    EXPECT_EQ(r.buffer.timestamp_ns - first, i * kPeriodNs);
    const auto now = std::chrono::steady_clock::now().time_since_epoch();
    EXPECT_LE(r.buffer.timestamp_ns, std::chrono::duration_cast<std::chrono::nanoseconds>(now).count());
  }
}

TEST(EmulatedCamera, ASlowReaderFindsItsBuffersFullThenAGap) {
  EmulatedCamera camera(numbered_stream({}), 0, "emulated", {});
  camera.open();
  read(camera);
  std::this_thread::sleep_for(std::chrono::nanoseconds(10 * kPeriodNs));
  for (std::uint32_t i = 1; i <= 4; ++i) EXPECT_EQ(read(camera).buffer.sequence, i);
  EXPECT_GE(read(camera).buffer.sequence, 10u);
}

TEST(EmulatedCamera, PlaysItsFaultsAndComesBackAfterALoss) {
  EmulatedCamera camera(numbered_stream({"corrupt@1", "truncated@2", "lost@4+0.1s"}), 0, "emulated", {});
  camera.open();
  EXPECT_EQ(read(camera).result, Dequeued::frame);
  EXPECT_EQ(read(camera).result, Dequeued::corrupt);
  EXPECT_EQ(camera.last_error(), "emulated: buffer 1 flagged as bad by the driver");
  EXPECT_EQ(read(camera).result, Dequeued::corrupt);
  EXPECT_EQ(camera.last_error(), "emulated: buffer 2 came back short");
  EXPECT_EQ(read(camera).buffer.sequence, 3u);
  EXPECT_EQ(read(camera).result, Dequeued::lost);
  EXPECT_EQ(camera.last_error(), "emulated: VIDIOC_DQBUF: No such device");
  camera.close();
  expect_error([&] { camera.open(); }, "emulated: cannot open: No such file or directory");
  std::this_thread::sleep_for(150ms);
  camera.open();
  EXPECT_GE(read(camera).buffer.sequence, 4u + 5u);  // nothing captured while it was away
}

TEST(EmulatedCamera, AStepDropsTheRightCamerasFrame) {
  const auto stream = numbered_stream({"step@2"}, 2);
  EmulatedCamera left(stream, 0, "left", {}), right(stream, 1, "right", 3ms);
  left.open();
  right.open();
  for (std::uint32_t i : {0u, 1u, 2u, 3u}) EXPECT_EQ(read(left).buffer.sequence, i);
  for (std::uint32_t i : {0u, 1u, 3u}) EXPECT_EQ(read(right).buffer.sequence, i);
}

TEST(EmulatedStream, TheHandLeavesAndComesBack) {
  const auto stream = numbered_stream({"hand-away@3+2"});
  for (std::uint32_t frame : {2u, 5u}) EXPECT_NE(stream->buffer(0, frame)[0], 200);
  for (std::uint32_t frame : {3u, 4u}) EXPECT_EQ(stream->buffer(0, frame)[0], 200);
}

sh::synth::SynthOptions tiny_scene() {
  sh::synth::SynthOptions o;
  o.rig = sh::test::quarter_rig();
  o.frames = 100;
  return o;
}

sh::platform::CaptureOptions quick_options() {
  sh::platform::CaptureOptions o;
  o.stall_timeout = 100ms;
  o.first_backoff = 5ms;
  o.max_backoff = 20ms;
  return o;
}

TEST(EmulatedSource, ServesTheSceneSideBySideThroughItsFaults) {
  sh::platform::EmulatedOptions o = sh::platform::parse_emulated("side-by-side,loop=3,corrupt@3,lost@6+0.1s");
  o.fps = kFps;
  const auto source = sh::platform::open_emulated_source(o, tiny_scene(), quick_options());
  EXPECT_EQ(source->width(), 160);
  EXPECT_EQ(source->describe_format(),
            "emulated camera (emulated): YUYV 320x120 at 50 fps, split into two 160x120 views");
  const sh::StereoFrame* f = source->next();
  EXPECT_FALSE(f->has_joints || f->has_mask || f->has_depth) << "no ground truth";
  while (source->counters().reopens == 0) source->next();
  const sh::platform::CaptureCounters& c = source->counters();
  EXPECT_EQ(c.corrupt, 1u);
  EXPECT_EQ(c.lost, 1u);
  EXPECT_EQ(c.dropped_camera, 0u);
  EXPECT_EQ(source->health().camera, sh::CameraState::streaming);
}

TEST(EmulatedSource, PairsTwoCamerasAndDropsTheFrameWithoutAPartner) {
  sh::platform::EmulatedOptions o = sh::platform::parse_emulated("paired,loop=2,step@4");
  o.fps = kFps;
  const auto source = sh::platform::open_emulated_source(o, tiny_scene(), quick_options());
  for (int i = 0; i < 8; ++i) EXPECT_FALSE(source->next()->stale);
  EXPECT_EQ(source->counters().dropped_pairing, 1u);
  EXPECT_EQ(source->counters().dropped_camera, 1u);
}

TEST(EmulatedSource, NamesWhatItCannotRead) {
  expect_error([] { sh::platform::parse_emulated("sideways"); }, "the layout is side-by-side or paired");
  expect_error([] { sh::platform::parse_emulated("paired,loop=0"); }, "'loop=0'");
  expect_error([] { sh::platform::parse_emulated("paired,lost@3"); }, "a loss needs its length in seconds");
  expect_error([] { sh::platform::parse_emulated("paired,jam@3"); }, "fault 'jam@3': unknown kind");
  expect_error([] { sh::platform::parse_emulated("paired,corrupt@x"); }, "the frame is not a number");
  expect_error([] { sh::platform::parse_emulated("paired,corrupt@3+0"); }, "the count is not a number of frames");
  expect_error([] { sh::platform::parse_emulated("side-by-side,step@3"); }, "a step needs two cameras");
}

}  // namespace

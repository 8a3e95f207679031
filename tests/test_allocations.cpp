// The per-frame call must not touch the heap: global operator new and malloc are
// counted while a frame runs (after one warm-up frame).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <thread>

#include "eval/scene.hpp"
#include "face_and_hand.hpp"
#include "fake_camera.hpp"
#include "link/pose_link.hpp"
#include "pipeline/hand_pipeline.hpp"
#include "pipeline/runner.hpp"
#include "pipeline/status_line.hpp"
#include "platform/emulated_source.hpp"
#include "platform/stereo_capture.hpp"
#include "quarter_rig.hpp"
#include "rectify/rectifier.hpp"
#include "segment/hand_segmenter.hpp"
#include "skin/background_gmm.hpp"
#include "skin/skin_model.hpp"
#include "stereo/constrained_stereo.hpp"
#include "stereo/stereo.hpp"
#include "synth/synth_source.hpp"
#include "track/tracker.hpp"

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
void note() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

// The replacements pair new with malloc and delete with free by design.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  note();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  note();
  if (void* p = std::aligned_alloc(static_cast<std::size_t>(a),
                                   (n + static_cast<std::size_t>(a) - 1) & ~(static_cast<std::size_t>(a) - 1)))
    return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}

#if defined(__SANITIZE_ADDRESS__)
// ASan owns malloc: only operator new is counted there.
constexpr bool kCountsMalloc = false;
#else
constexpr bool kCountsMalloc = true;
// malloc itself, for C code and the C library; glibc exports its implementation.
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t s) {
  note();
  return __libc_calloc(n, s);
}
extern "C" void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
#endif

namespace {

long allocations_during(const auto& f) {
  allocations = 0;
  counting = true;
  f();
  counting = false;
  return allocations.load();
}

TEST(Allocations, CounterSeesAnAllocation) {
  // Volatile stores keep the compiler from eliding the pairs.
  EXPECT_GE(allocations_during([] {
              int* volatile p = new int(3);
              delete p;
            }),
            1);
  if (kCountsMalloc) {
    EXPECT_GE(allocations_during([] {
                void* volatile p = std::malloc(10);
                std::free(p);
              }),
              1);
  }
}

void expect_no_frame_allocation(int threads) {
  const auto scene = sh::make_layered_scene(160, 120, 2);
  for (auto guide : {sh::GuideKind::grey, sh::GuideKind::rgb})
    for (int subsample : {1, 2}) {
      sh::StereoConfig c;
      c.width = 160;
      c.height = 120;
      c.num_disparities = scene.num_disparities;
      c.guide = guide;
      c.subsample = subsample;
      c.threads = threads;
      c.cache_budget = 60000;  // several tiles
      sh::TraditionalStereo stereo(c);
      stereo.compute(scene.left, scene.right);
      EXPECT_EQ(allocations_during([&] { stereo.compute(scene.left, scene.right); }), 0)
          << "threads " << threads << " subsample " << subsample;
      stereo.set_region({21, 13, 130, 97});
      EXPECT_EQ(allocations_during([&] { stereo.compute(scene.left, scene.right); }), 0)
          << "region, threads " << threads << " subsample " << subsample;
    }
  sh::StereoConfig c;
  c.width = 160;
  c.height = 120;
  c.num_disparities = scene.num_disparities;
  c.threads = threads;
  c.aggregation = sh::Aggregation::semiglobal;
  sh::TraditionalStereo stereo(c);
  stereo.compute(scene.left, scene.right);
  EXPECT_EQ(allocations_during([&] { stereo.compute(scene.left, scene.right); }), 0) << "semi-global";
  stereo.set_region({21, 13, 130, 97});
  EXPECT_EQ(allocations_during([&] { stereo.compute(scene.left, scene.right); }), 0) << "semi-global region";
}

TEST(Allocations, StereoFrameDoesNotAllocate) {
  expect_no_frame_allocation(1);
}
TEST(Allocations, ThreadedStereoFrameDoesNotAllocate) {
  expect_no_frame_allocation(2);
}

TEST(Allocations, SkinAndSegmentationFrameDoesNotAllocate) {
  const auto scene = sh::make_layered_scene(160, 120, 2);
  const sh::SkinModel skin = sh::SkinModel::generic();
  sh::BackgroundGmm gmm(160, 120);
  sh::HandSegmenter segmenter(160, 120, 1000.0f);
  sh::ImageU8 p_skin(160, 120), fg(160, 120);
  for (const auto aggregation : {sh::Aggregation::guided, sh::Aggregation::semiglobal}) {
    sh::StereoConfig c;
    c.width = 160;
    c.height = 120;
    c.num_disparities = scene.num_disparities;
    c.aggregation = aggregation;
    sh::ConstrainedStereo stereo(c);
    auto frame = [&] {
      gmm.apply(scene.left, fg);
      skin.lookup(scene.left, p_skin);
      segmenter.segment(p_skin, stereo.compute(scene.left, scene.right, p_skin), &stereo.unsupported());
    };
    frame();
    EXPECT_EQ(allocations_during(frame), 0) << (aggregation == sh::Aggregation::guided ? "guided" : "semi-global");
  }
}

TEST(Allocations, RectifiedFrameDoesNotAllocate) {
  sh::StereoCalibration c;
  c.source = "generated";
  c.width = 160;
  c.height = 120;
  c.left.K = c.right.K = {150.0, 0.0, 80.0, 0.0, 150.0, 60.0, 0.0, 0.0, 1.0};
  c.left.distortion = c.right.distortion = {-0.2, 0.05, 0.001, 0.0, 0.0, 0.0, 0.0, 0.0};
  c.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  c.T = {-60.0, 0.0, 0.0};
  const sh::Rectifier rectifier(c, 160, 120);
  for (const int channels : {1, 3}) {
    const sh::ImageU8 raw(160, 120, channels, 90);
    sh::ImageU8 left, right;
    rectifier.rectify(raw, raw, left, right);  // sizes the outputs
    EXPECT_EQ(allocations_during([&] { rectifier.rectify(raw, raw, left, right); }), 0) << channels << " channels";
  }
}

TEST(Allocations, SyntheticFrameDoesNotAllocate) {
  sh::synth::SynthOptions o;
  o.background = sh::synth::Background::b5;  // animated
  o.rig = sh::test::quarter_rig();
  o.frames = 3;
  sh::synth::SynthSource source(o);
  source.next();
  EXPECT_EQ(allocations_during([&] { EXPECT_NE(source.next(), nullptr); }), 0);
}

// A captured frame (on a scripted device: the buffers are the driver's, as with mmap):
// YUYV to RGB, the side-by-side split, the timestamp pairing.
TEST(Allocations, CapturedFrameDoesNotAllocate) {
  sh::platform::SideBySideSource side_by_side(std::make_unique<sh::test::FakeCamera>("sbs", 320, 120));
  side_by_side.next();
  EXPECT_EQ(allocations_during([&] { EXPECT_FALSE(side_by_side.next()->stale); }), 0);
  sh::platform::PairedSource paired(std::make_unique<sh::test::FakeCamera>("left", 160, 120),
                                    std::make_unique<sh::test::FakeCamera>("right", 160, 120));
  paired.next();
  EXPECT_EQ(allocations_during([&] { EXPECT_FALSE(paired.next()->stale); }), 0);
}

// The known exception: libjpeg-turbo (Debian 12's 2.1.5) mallocs and frees its per-image
// pools inside every decode, 9 blocks a frame (no growth: the same 9 each frame). Our
// side (the output image, the split) allocates nothing on top of them.
TEST(Allocations, MjpegFrameAllocatesOnlyLibjpegsPools) {
  std::vector<std::uint8_t> jpeg = sh::test::jpeg_of(std::vector<std::uint8_t>(320 * 120 * 3, 128), 320, 120);
  sh::platform::SideBySideSource source(
      std::make_unique<sh::test::FakeCamera>("mjpeg", 320, 120, sh::platform::kMjpeg, jpeg));
  source.next();
  EXPECT_LE(allocations_during([&] { EXPECT_FALSE(source.next()->stale); }), kCountsMalloc ? 9 : 0);
}

// A 160x120 synthetic sequence of three frames.
sh::synth::SynthOptions small_synthetic(sh::synth::Background background) {
  sh::synth::SynthOptions o;
  o.background = background;
  o.rig = sh::test::quarter_rig();
  o.frames = 3;
  return o;
}

TEST(Allocations, TrackingFrameDoesNotAllocate) {
  const sh::synth::SynthOptions o = small_synthetic(sh::synth::Background::b2);
  sh::synth::SynthSource source(o);
  const sh::StereoFrame* f = source.next();
  sh::ImageF32 depth(160, 120);
  for (std::size_t i = 0; i < depth.pixels.size(); ++i) depth.pixels[i] = f->depth_mm.pixels[i];
  const sh::ImageU8 empty(160, 120);
  for (auto kind : {sh::track::TrackerKind::icppso, sh::track::TrackerKind::pso}) {
    sh::track::TrackerConfig c;
    c.kind = kind;
    sh::track::Tracker tracker({160, 120, o.rig.fx, o.rig.fy, o.rig.cx, o.rig.cy}, c);
    // Searching, tracking and losing the hand.
    EXPECT_EQ(allocations_during([&] { tracker.track(f->mask, depth); }), 0);
    sh::track::Pose pose;
    std::copy(f->pose.begin(), f->pose.end(), pose.begin());
    tracker.start_from(pose, f->hand_scale);
    EXPECT_EQ(allocations_during([&] { tracker.track(f->mask, depth); }), 0);
    EXPECT_EQ(allocations_during([&] { tracker.track(empty, depth); }), 0);
  }
}

// The segmenter falls to a face when the hand leaves and doubts it: the pipeline looks
// around the whole image once every look_around_every frames, and takes the hand again
// when it comes back.
TEST(Allocations, LookingAroundForANearerHandDoesNotAllocate) {
  const sh::StereoRig rig = sh::test::quarter_rig();
  sh::HandPipeline pipeline(rig, sh::test::stereo_config(rig, 96), sh::StereoKind::constrained,
                            sh::SkinModel::generic(), {});
  sh::test::FaceAndHand scene(rig);
  const sh::Rect whole = sh::Rect::whole(rig.width, rig.height);
  const auto frame = [&] {
    pipeline.skin(scene.left);
    // The stereo of a look around (the whole image and window). No tracker: its search on
    // the face, frame after frame, takes minutes under qemu (TrackingFrameDoesNotAllocate).
    if (pipeline.stereo_region() == whole) pipeline.disparity(scene.left, scene.left);
    const sh::ImageU8& mask = pipeline.segment(scene.disparity);
    pipeline.follow_hand(mask, scene.disparity);
  };
  frame();
  scene.hand(false);
  frame();
  frame();
  ASSERT_TRUE(pipeline.segmenter().doubtful());
  const int every = sh::HandPipeline::look_around_every;
  EXPECT_EQ(allocations_during([&] {
              for (int i = 0; i < every; ++i) frame();
            }),
            0);
  scene.hand(true);
  EXPECT_EQ(allocations_during([&] {
              for (int i = 0; i <= every; ++i) frame();
            }),
            0);
  EXPECT_FALSE(pipeline.segmenter().doubtful());
}

// The main job's frame: skin, constrained stereo, hand mask, depth and tracking.
TEST(Allocations, HandPipelineFrameDoesNotAllocate) {
  sh::synth::SynthOptions o = small_synthetic(sh::synth::Background::b2);
  o.frames = 4;
  sh::synth::SynthSource source(o);
  sh::StereoConfig c;
  // A window that the hand narrows.
  c.width = 160;
  c.height = 120;
  c.min_disparity = 0;
  c.num_disparities = 144;
  c.max_disparity = 160;
  sh::HandPipeline pipeline(o.rig, c, sh::StereoKind::constrained, sh::SkinModel::generic(), {});
  const sh::StereoFrame* f = nullptr;
  for (int i = 0; i < 3; ++i) {
    f = source.next();
    pipeline.process(f->left, f->right);
  }
  EXPECT_EQ(pipeline.search_window().min_disparity, c.min_disparity);  // the far end stays
  EXPECT_LT(pipeline.search_window().num_disparities, c.num_disparities);
  EXPECT_NE(pipeline.stereo_region(), sh::Rect::whole(160, 120));  // the hand's region
  f = source.next();
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(allocations_during([&] { pipeline.process(f->left, f->right); }), 0);

  // With the pose link on: a hand message every frame, and on this one (2 s on) a hello
  // and a status message too, with a camera's trouble.
  sh::link::LinkWriter writer(sh::platform::make_sink("file:/dev/null"));
  sh::link::PoseLink poses(writer, sh::link::make_hello(160, 120, o.rig.fx, o.rig.fy, o.rig.cx, o.rig.cy, 120));
  const sh::SourceHealth health{{1, 2}, sh::CameraState::stalled, 1, 1, "camera /dev/video0 reopened"};
  const auto frame = [&] {
    const sh::track::TrackResult& r = pipeline.process(f->left, f->right);
    poses.frame({*f, r, 0, 0.03, 1, 64, pipeline.stage_seconds(), health});
  };
  frame();
  std::this_thread::sleep_for(std::chrono::milliseconds(2100));
  EXPECT_EQ(allocations_during(frame), 0);
  ASSERT_TRUE(writer.flush(std::chrono::seconds(2)));
  EXPECT_EQ(writer.dropped() + writer.failures(), 0u);
}

// A whole `run` frame as the main job runs it: emulated cameras (side by side, and a pair)
// through the capture sources, the pipeline, the status line, and the pose link measuring
// each pose's latency; a status, and side by side a hello, on the way.
TEST(Allocations, RunFrameWithEmulatedCaptureAndTheLinkDoesNotAllocate) {
  sh::synth::SynthOptions o = small_synthetic(sh::synth::Background::b2);
  o.frames = 100;
  sh::StereoConfig c;
  c.width = 160;
  c.height = 120;
  c.num_disparities = 144;
  c.max_disparity = 160;
  for (const bool paired : {false, true}) {
    sh::platform::EmulatedOptions cameras;
    cameras.paired = paired;
    cameras.loop = 4;
    cameras.fps = 60;
    const auto source = sh::platform::open_emulated_source(cameras, o);
    sh::HandPipeline pipeline(o.rig, c, sh::StereoKind::constrained, sh::SkinModel::generic(), {});
    std::FILE* null = std::fopen("/dev/null", "w");
    sh::StatusLine status(null, 100, false);
    sh::link::LinkWriter writer(sh::platform::make_sink("file:/dev/null"), {.measure_latency = true});
    sh::link::PoseLink poses(writer, sh::link::make_hello(160, 120, o.rig.fx, o.rig.fy, o.rig.cx, o.rig.cy, 120));
    sh::PoseSink* const sinks[] = {&status, &poses};
    sh::run_frames(*source, pipeline, 3, sinks);
    if (!paired) std::this_thread::sleep_for(std::chrono::milliseconds(2100));
    EXPECT_EQ(allocations_during([&] { sh::run_frames(*source, pipeline, 12, sinks); }), 0)
        << (paired ? "paired" : "side by side");
    EXPECT_EQ(source->counters().frames, 15u);
    EXPECT_GT(writer.latency().count(), 0u);
    std::fclose(null);
  }
}

// The host's commands, read on the writer's thread while the poses go out (UDP on
// loopback: the peer answers the writer's datagrams with commands): no allocation either.
TEST(Allocations, ReadingTheHostsCommandsDoesNotAllocate) {
  const int peer = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t size = sizeof a;
  ASSERT_EQ(::bind(peer, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::getsockname(peer, reinterpret_cast<sockaddr*>(&a), &size), 0);
  std::atomic<int> trains{0};
  sh::link::LinkWriter writer(sh::platform::make_sink("udp:127.0.0.1:" + std::to_string(ntohs(a.sin_port))),
                              {.on_command = [&](sh::link::CommandCode) { ++trains; }});
  sh::link::Frame pose, train;
  sh::link::encode({0, 0, sh::link::make_hello(160, 120, 200, 200, 80, 60, 120)}, pose);
  sh::link::encode({0, 0, sh::link::Command{sh::link::CommandCode::train}}, train);
  writer.push(pose);
  ASSERT_TRUE(writer.flush(std::chrono::seconds(2)));
  sockaddr_in device{};
  socklen_t device_size = sizeof device;
  std::uint8_t datagram[600];
  ASSERT_GT(::recvfrom(peer, datagram, sizeof datagram, 0, reinterpret_cast<sockaddr*>(&device), &device_size), 0);
  EXPECT_EQ(allocations_during([&] {
              for (int i = 0; i < 10; ++i) {
                ::sendto(peer, train.bytes.data(), train.size, 0, reinterpret_cast<sockaddr*>(&device), device_size);
                writer.push(pose);
                std::this_thread::sleep_for(std::chrono::milliseconds(5));
              }
              for (int wait = 0; wait < 200 && trains < 10; ++wait)
                std::this_thread::sleep_for(std::chrono::milliseconds(10));
            }),
            0);
  EXPECT_EQ(trains, 10);
  EXPECT_EQ(writer.commands_refused(), 0u);
  ::close(peer);
}

}  // namespace

// The device binary's service parts: the stop signals, systemd's messages, and a stop that
// ends the frame loop, a camera's wait and the link's writer in time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <thread>

#include "fake_camera.hpp"
#include "link/link_writer.hpp"
#include "notify_socket.hpp"
#include "pipeline/runner.hpp"
#include "platform/service_notify.hpp"
#include "platform/stereo_capture.hpp"
#include "platform/stop_signals.hpp"
#include "quarter_rig.hpp"

namespace {

using sh::platform::SignalRequest;
using sh::test::FakeCamera;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// One process: the signals' flags, once set by a stop, stay set.
TEST(StopSignals, HupAsksForAReloadUsr1ForATrainingAndTermOrIntForAStopThatOutranksThem) {
  sh::platform::catch_stop_signals();
  EXPECT_FALSE(sh::platform::interrupted());
  std::raise(SIGHUP);
  EXPECT_TRUE(sh::platform::interrupted());
  EXPECT_EQ(sh::platform::signal_request(), SignalRequest::reload);
  std::raise(SIGUSR1);
  EXPECT_EQ(sh::platform::signal_request(), SignalRequest::reload);
  const auto both = sh::platform::take_restart();
  ASSERT_TRUE(both);
  EXPECT_TRUE(both->reload && both->train);
  EXPECT_FALSE(sh::platform::interrupted());
  EXPECT_EQ(sh::platform::signal_request(), SignalRequest::none);
  EXPECT_FALSE(sh::platform::take_restart());
  sh::platform::ask(SignalRequest::train);  // as the link's train command does
  EXPECT_EQ(sh::platform::signal_request(), SignalRequest::train);
  const auto train = sh::platform::take_restart();
  ASSERT_TRUE(train);
  EXPECT_TRUE(train->train && !train->reload);
  std::raise(SIGTERM);
  EXPECT_TRUE(sh::platform::interrupted());
  EXPECT_EQ(sh::platform::signal_request(), SignalRequest::stop);
  std::raise(SIGHUP);
  EXPECT_FALSE(sh::platform::take_restart());
  EXPECT_EQ(sh::platform::signal_request(), SignalRequest::stop);
  EXPECT_TRUE(sh::platform::interrupted());
}

TEST(ServiceNotifier, SendsReadyStatusAndTheWatchdogsKeepAlive) {
  sh::test::NotifySocket socket("sh-notify");
  ::setenv("NOTIFY_SOCKET", socket.path().c_str(), 1);
  ::setenv("WATCHDOG_USEC", "200000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  const sh::platform::ServiceNotifier notifier;
  EXPECT_EQ(notifier.watchdog_interval(), 100ms);
  notifier.ready("30.0 fps, tracking left");
  EXPECT_EQ(socket.receive(), "WATCHDOG=1\nREADY=1\nSTATUS=30.0 fps, tracking left");
  notifier.alive("29.5 fps, searching");
  EXPECT_EQ(socket.receive(), "WATCHDOG=1\nSTATUS=29.5 fps, searching");
  notifier.stopping();
  EXPECT_EQ(socket.receive(), "WATCHDOG=1\nSTOPPING=1\nSTATUS=stopping");
  notifier.reloading();
  EXPECT_TRUE(socket.receive().starts_with("WATCHDOG=1\nRELOADING=1\nMONOTONIC_USEC="));

  // Another process's watchdog, or none: no keep-alive.
  ::setenv("WATCHDOG_PID", "1", 1);
  EXPECT_EQ(sh::platform::ServiceNotifier().watchdog_interval(), 0us);
  ::unsetenv("WATCHDOG_PID");
  ::unsetenv("WATCHDOG_USEC");
  const sh::platform::ServiceNotifier unwatched;
  EXPECT_EQ(unwatched.watchdog_interval(), 0us);
  unwatched.alive("1.0 fps, lost");
  EXPECT_EQ(socket.receive(), "STATUS=1.0 fps, lost");
  ::unsetenv("NOTIFY_SOCKET");
}

// A stalled camera: the last frame again, 100 times (a loop that ignores the stop fails
// the test instead of hanging it).
class StalledSource final : public sh::StereoSource {
 public:
  explicit StalledSource(const sh::StereoRig& rig) {
    frame_.left = frame_.right = sh::ImageU8(rig.width, rig.height, 3);
    frame_.stale = true;
  }
  int width() const override { return frame_.left.width; }
  int height() const override { return frame_.left.height; }
  const sh::StereoFrame* next() override { return ++given_ > 100 ? nullptr : &frame_; }

 private:
  sh::StereoFrame frame_;
  int given_ = 0;
};

// Asks the loop to stop while frame `at` is in hand; counts the finish.
struct StopAt final : sh::PoseSink {
  std::atomic<bool>& stop;
  std::int64_t at;
  int finished = 0;
  StopAt(std::atomic<bool>& s, std::int64_t frame) : stop(s), at(frame) {}
  void frame(const sh::FrameOutcome& o) override {
    if (o.number == at) stop = true;
  }
  void finish() override { ++finished; }
};

TEST(RunFrames, WithoutALimitEndsAfterTheFrameInHandWhenStopped) {
  const sh::StereoRig rig = sh::test::quarter_rig();
  sh::HandPipeline pipeline(rig, sh::test::stereo_config(rig, 64), sh::StereoKind::constrained,
                            sh::SkinModel::generic(), {});
  StalledSource source(rig);
  std::atomic<bool> stop{false};
  StopAt sink(stop, 2);
  sh::PoseSink* const sinks[] = {&sink};
  EXPECT_EQ(sh::run_frames(source, pipeline, 0, sinks, &stop), 3);
  EXPECT_EQ(sink.finished, 1);
  EXPECT_EQ(sh::run_frames(source, pipeline, 0, sinks, &stop), 0);  // stopped before it starts
}

// A camera's wait ends soon after a stop, however long its stall timeout or back-off.
double seconds_until_stopped(FakeCamera::Kind kind) {
  auto camera = std::make_unique<FakeCamera>("/dev/video9", 16, 2);
  camera->script.assign(1000, {kind, 0, 0});
  std::atomic<bool> stop{false};
  sh::platform::CaptureOptions o;
  o.stall_timeout = 10s;
  o.first_backoff = o.max_backoff = 10s;
  o.stop = &stop;
  sh::platform::SideBySideSource source(std::move(camera), o);
  std::thread stopper([&] {
    std::this_thread::sleep_for(100ms);
    stop = true;
  });
  const auto t0 = Clock::now();
  const sh::StereoFrame* f = source.next();
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  stopper.join();
  EXPECT_EQ(f, nullptr);
  return seconds;
}

TEST(SideBySideSource, AStopEndsTheWaitForASilentOrLostCamera) {
  EXPECT_LT(seconds_until_stopped(FakeCamera::Kind::silent), 2.0);
  EXPECT_LT(seconds_until_stopped(FakeCamera::Kind::lost), 2.0);
}

// A device that takes nothing, each write given up after its timeout.
class StalledSink final : public sh::platform::ByteSink {
 public:
  void open() override { open_ = true; }
  void close() override { open_ = false; }
  bool is_open() const override { return open_; }
  sh::platform::WriteResult write(std::span<const std::uint8_t>, std::chrono::milliseconds timeout) override {
    std::this_thread::sleep_for(timeout);
    return sh::platform::WriteResult::dropped;
  }
  const std::string& name() const override { return name_; }

 private:
  std::atomic<bool> open_{false};
  std::string name_ = "stalled";
};

// After a flush that found the device stalled, the writer stops within the write in
// progress (the frame loop's exit must not wait a write timeout more).
TEST(LinkWriter, StopsWithoutWaitingAgainForAStalledDevice) {
  auto writer = std::make_unique<sh::link::LinkWriter>(std::make_unique<StalledSink>(),
                                                       sh::link::LinkWriterConfig{.write_timeout = 1000ms});
  const auto t0 = Clock::now();
  sh::link::Frame frame{};
  frame.size = 8;
  for (int i = 0; i < 3; ++i) writer->push(frame);  // one in the write, two queued
  EXPECT_FALSE(writer->flush(100ms));
  writer.reset();
  // The write in progress ends 1 s after it began; waiting again would take a second more.
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 1.5);
}

}  // namespace

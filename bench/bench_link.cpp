// The pose link's cost to the frame loop: encoding a hand message, and PoseLink::frame
// (encode + enqueue, with a status message each second) with the writer draining to
// /dev/null, or with its port unplugged (a serial path that is not there: the writer
// backs off and the queue drops the oldest). max_push_us is the longest single call.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "link/pose_link.hpp"

namespace {

using namespace sh;

struct Frames {
  StereoFrame frame;
  track::TrackResult result;
  Frames() {
    for (int j = 0; j < 21; ++j) result.smoothed[j] = {10.f * j - 100, -5.f * j, 400 + 1.5f * j};
    for (int i = 0; i < 26; ++i) result.pose[i] = i < 3 ? 100.f * i : 0.01f * i;
    result.state = track::TrackState::tracking;
    result.confidence = 0.8f;
  }
  FrameOutcome outcome(int n) {
    frame.timestamp_ns = n * 33'333'333LL;
    return {frame, result, n, 0.03, 0.3, 64, {0.001, 0.02, 0.002, 0.007}};
  }
};

void BM_EncodeHand(benchmark::State& state) {
  Frames f;
  link::Message m{1, 2, link::HandPose{}};
  auto& hand = std::get<link::HandPose>(m.body);
  hand.joints_mm = f.result.smoothed;
  hand.pose = f.result.pose;
  link::Frame out;
  for (auto _ : state) {
    link::encode(m, out);
    benchmark::DoNotOptimize(out.bytes.data());
    ++m.seq;
  }
}
BENCHMARK(BM_EncodeHand);

void pose_link_frames(benchmark::State& state, const char* spec) {
  Frames f;
  link::LinkWriter writer(platform::make_sink(spec));
  link::PoseLink poses(writer, link::make_hello(640, 480, 822.8f, 822.8f, 318.5f, 250.3f, 120.054f));
  std::chrono::nanoseconds longest{0};
  int n = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    poses.frame(f.outcome(n++));
    longest = std::max(longest, std::chrono::steady_clock::now() - t0);
  }
  state.counters["max_push_us"] = static_cast<double>(longest.count()) / 1e3;
  state.counters["dropped"] = writer.dropped();
}
void BM_PoseLinkFrame(benchmark::State& state) {
  pose_link_frames(state, "file:/dev/null");
}
void BM_PoseLinkFrameUnplugged(benchmark::State& state) {
  pose_link_frames(state, "serial:/nonexistent/ttyACM0");
}
BENCHMARK(BM_PoseLinkFrame)->MinTime(1.0);
BENCHMARK(BM_PoseLinkFrameUnplugged)->MinTime(1.0);

// 10 s of frames at 30 Hz with the port unplugged, as the frame loop meets it.
void BM_PoseLinkUnpluggedAt30Hz(benchmark::State& state) {
  for (auto _ : state) {
    Frames f;
    link::LinkWriter writer(platform::make_sink("serial:/nonexistent/ttyACM0"));
    link::PoseLink poses(writer, link::make_hello(640, 480, 822.8f, 822.8f, 318.5f, 250.3f, 120.054f));
    std::chrono::nanoseconds longest{0}, total{0};
    for (int n = 0; n < 300; ++n) {
      const auto t0 = std::chrono::steady_clock::now();
      poses.frame(f.outcome(n));
      const auto spent = std::chrono::steady_clock::now() - t0;
      longest = std::max(longest, spent);
      total += spent;
      std::this_thread::sleep_until(t0 + std::chrono::microseconds(33333));
    }
    state.counters["max_push_us"] = static_cast<double>(longest.count()) / 1e3;
    state.counters["mean_push_us"] = static_cast<double>(total.count()) / 300e3;
    state.counters["dropped"] = writer.dropped();
  }
}
BENCHMARK(BM_PoseLinkUnpluggedAt30Hz)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
BENCHMARK_MAIN();

#pragma once
#include <array>
#include <chrono>
#include <cstdint>

#include "link/link_writer.hpp"
#include "link/protocol.hpp"
#include "pipeline/pose_sink.hpp"
#include "platform/thermal.hpp"

namespace sh::link {

// The frame loop's side of the link: a hand message per fresh frame, a status message
// (with the source's camera) each second and when the host asks for one, a hello whenever
// the device opens and every 2 s; all encoded in place and queued on the writer.
// Allocates nothing per frame.
class PoseLink final : public PoseSink {
 public:
  PoseLink(LinkWriter& writer, const Hello& hello);
  void frame(const FrameOutcome& outcome) override;
  void finish() override;  // a last status, then what is queued is sent, for at most 0.3 s
  // The profile's state changed (training, done, nothing learnt): a status says so now.
  void note_profile(Profile profile);
  // A frame without a pose (the training phase): the hello and the status when due or asked.
  void idle();

 private:
  using Clock = std::chrono::steady_clock;
  // One second of a stage's latencies, in microseconds.
  struct Window {
    std::array<std::uint32_t, 256> samples{};
    int count = 0;
    void add(double seconds);
    StageLatency take();
  };
  void queue(Message m, std::int64_t captured_ns = 0);
  void send_hand(const FrameOutcome& o);
  void note_source(const SourceHealth& h);
  void send_status(Clock::time_point now);
  void send_hello_if_due(Clock::time_point now);
  static std::uint64_t micros(Clock::time_point t);

  LinkWriter& writer_;
  Hello hello_;
  platform::Thermometer thermometer_;
  Frame frame_;
  Message message_;
  std::uint16_t seq_ = 0;
  Status status_;
  std::array<Window, kStages> windows_;
  bool was_tracking_ = false;
  bool unreported_ = false;  // frames since the last status
  Clock::time_point next_status_, next_hello_;
};

// The hello of this build on `rig`.
Hello make_hello(int width, int height, float fx, float fy, float cx, float cy, float baseline_mm);

}  // namespace sh::link

#pragma once
#include <chrono>

#include "pipeline/pose_sink.hpp"
#include "platform/service_notify.hpp"

namespace sh::app {

// The frame loop's news for the service manager: ready at the first frame (start-up done,
// the input delivering), then a status line (frame rate, tracking, the camera's trouble)
// every watchdog interval, at most every 5 s, which also keeps the watchdog quiet: a loop
// that stops turning is killed and restarted. After the last frame: stopping, or
// reloading when SIGHUP ended the loop.
class ServiceReport final : public PoseSink {
 public:
  ServiceReport();
  void frame(const FrameOutcome& outcome) override;
  void finish() override;

 private:
  using Clock = std::chrono::steady_clock;
  void report(const FrameOutcome& outcome, Clock::time_point now);

  platform::ServiceNotifier notifier_;
  Clock::duration interval_;
  bool ready_ = false;
  Clock::time_point since_;
  int fresh_ = 0;  // fresh frames since the last report
};

}  // namespace sh::app

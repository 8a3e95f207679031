#include "app/service_report.hpp"

#include <algorithm>
#include <cstdio>

#include "platform/stop_signals.hpp"

namespace sh::app {
namespace {

constexpr std::chrono::seconds kLongestInterval{5};

const char* tracking_text(const track::TrackResult& r) {
  if (r.state == track::TrackState::searching) return "searching";
  if (r.state == track::TrackState::lost) return "lost";
  return r.shape.side == track::Handedness::left ? "tracking left" : "tracking right";
}

}  // namespace

ServiceReport::ServiceReport() {
  const auto watchdog = notifier_.watchdog_interval();
  interval_ = watchdog.count() > 0 ? std::min<Clock::duration>(watchdog, kLongestInterval) : kLongestInterval;
}

void ServiceReport::frame(const FrameOutcome& o) {
  const auto now = Clock::now();
  fresh_ += !o.frame.stale;
  if (!ready_ || now - since_ >= interval_) report(o, now);
}

void ServiceReport::report(const FrameOutcome& o, Clock::time_point now) {
  const double seconds = std::chrono::duration<double>(now - since_).count();
  char status[160];
  const std::string_view trouble = o.health.trouble;
  std::snprintf(status, sizeof status, "%.1f fps, %s%s%.*s", ready_ ? fresh_ / seconds : 0.0, tracking_text(o.result),
                trouble.empty() ? "" : "; camera: ", static_cast<int>(trouble.size()), trouble.data());
  if (ready_)
    notifier_.alive(status);
  else
    notifier_.ready(status);
  ready_ = true;
  since_ = now;
  fresh_ = 0;
}

void ServiceReport::finish() {
  // A reload or a training starts the job again.
  const platform::SignalRequest request = platform::signal_request();
  if (request == platform::SignalRequest::reload || request == platform::SignalRequest::train)
    notifier_.reloading();
  else
    notifier_.stopping();
}

}  // namespace sh::app

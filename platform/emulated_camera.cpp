#include "platform/emulated_camera.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <thread>

#include "core/error.hpp"

namespace sh::platform {
namespace {

struct FaultName {
  std::string_view name;
  FaultKind kind;
};
constexpr FaultName kFaultNames[] = {{"lost", FaultKind::lost},
                                     {"corrupt", FaultKind::corrupt},
                                     {"truncated", FaultKind::truncated},
                                     {"step", FaultKind::step},
                                     {"hand-away", FaultKind::hand_away}};

[[noreturn]] void bad_fault(std::string_view item, const std::string& why) {
  throw Error("emulated: fault '" + std::string(item) + "': " + why +
              " (KIND@FRAME[+COUNT]: lost@300+2s, corrupt@500, truncated@510+3, step@700, hand-away@900+90)");
}

template <typename Number>
bool parse_number(std::string_view text, Number& value) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc{} && end == text.data() + text.size();
}

// The frame of a sequence played forward and back (no jump where the loop closes).
std::size_t back_and_forth(std::uint32_t frame, std::size_t frames) {
  if (frames < 2) return 0;
  const std::size_t i = frame % (2 * frames - 2);
  return i < frames ? i : 2 * frames - 2 - i;
}

}  // namespace

Fault parse_fault(std::string_view item) {
  const auto at = item.find('@');
  if (at == std::string_view::npos) bad_fault(item, "no '@'");
  Fault f;
  const auto* named = std::find_if(std::begin(kFaultNames), std::end(kFaultNames),
                                   [&](const FaultName& n) { return n.name == item.substr(0, at); });
  if (named == std::end(kFaultNames)) bad_fault(item, "unknown kind");
  f.kind = named->kind;
  const std::string_view when = item.substr(at + 1);
  const auto plus = when.find('+');
  if (!parse_number(when.substr(0, plus), f.frame)) bad_fault(item, "the frame is not a number");
  const std::string_view count = plus == std::string_view::npos ? std::string_view{} : when.substr(plus + 1);
  if (f.kind == FaultKind::lost) {
    if (count.empty() || count.back() != 's' || !parse_number(count.substr(0, count.size() - 1), f.seconds) ||
        !(f.seconds > 0 && f.seconds <= 3600))
      bad_fault(item, "a loss needs its length in seconds, from 0 to 3600, e.g. lost@300+2s");
  } else if (!count.empty() && (!parse_number(count, f.frames) || f.frames < 1)) {
    bad_fault(item, "the count is not a number of frames");
  }
  return f;
}

const Fault* EmulatedStream::fault(FaultKind kind, std::uint32_t frame) const {
  for (const Fault& f : faults)
    if (f.covers(kind, frame)) return &f;
  return nullptr;
}

const std::vector<std::uint8_t>& EmulatedStream::buffer(int view, std::uint32_t frame) const {
  const View& v = views[static_cast<std::size_t>(view)];
  if (const Fault* away = fault(FaultKind::hand_away, frame); away && !v.away.empty())
    return v.away[back_and_forth(frame - away->frame, v.away.size())];
  return v.scene[back_and_forth(frame, v.scene.size())];
}

EmulatedCamera::EmulatedCamera(std::shared_ptr<EmulatedStream> stream, int view, std::string name,
                               std::chrono::microseconds offset, int buffers)
    : stream_(std::move(stream)),
      view_(view),
      name_(std::move(name)),
      offset_(offset),
      buffers_(std::clamp(buffers, 1, kMaxBuffers)),
      period_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / stream_->format.fps))) {}

void EmulatedCamera::open() {
  const auto now = Clock::now();
  if (now < away_until_) throw Error(name_ + ": cannot open: No such file or directory");
  open_ = true;
  gone_ = false;
  free_ = buffers_;
  filled_count_ = 0;
  // Streaming starts now; the stream's first read starts its clock.
  next_capture_ = stream_->epoch == Clock::time_point{} ? 0 : first_frame_from(now);
}

EmulatedCamera::Clock::time_point EmulatedCamera::capture_time(std::uint32_t frame) const {
  return stream_->epoch + offset_ + period_ * frame;
}

std::uint32_t EmulatedCamera::first_frame_from(Clock::time_point t) const {
  const double periods =
      std::chrono::duration<double>(t - stream_->epoch - offset_) / std::chrono::duration<double>(period_);
  return static_cast<std::uint32_t>(std::max(0.0, std::ceil(periods)));
}

Dequeued EmulatedCamera::dequeue(std::chrono::milliseconds timeout, CapturedBuffer& out) {
  if (stream_->epoch == Clock::time_point{}) stream_->epoch = Clock::now();
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const auto now = Clock::now();
    capture_until(now);
    if (gone_) {
      last_error_ = name_ + ": VIDIOC_DQBUF: No such device";
      return Dequeued::lost;
    }
    if (filled_count_ > 0) break;
    if (now >= deadline) return Dequeued::timeout;
    std::this_thread::sleep_until(std::min(deadline, capture_time(next_capture_)));
  }
  return take(out) ? Dequeued::frame : Dequeued::corrupt;
}

void EmulatedCamera::capture_until(Clock::time_point now) {
  while (!gone_ && capture_time(next_capture_) <= now) capture(next_capture_++);
}

// What the driver does at a frame's time.
void EmulatedCamera::capture(std::uint32_t frame) {
  if (view_ == 0)
    if (const Fault* loss = stream_->fault(FaultKind::lost, frame)) {
      gone_ = true;
      away_until_ = capture_time(frame) +
                    std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(loss->seconds));
      return;
    }
  if (view_ == 1 && stream_->fault(FaultKind::step, frame)) return;
  if (free_ == 0) return;  // no buffer to fill: dropped, a sequence gap
  --free_;
  filled_[static_cast<std::size_t>(filled_count_++)] = frame;
}

// The oldest filled buffer; false (given back, last_error() saying why) for a bad one.
bool EmulatedCamera::take(CapturedBuffer& out) {
  const std::uint32_t frame = filled_[0];
  std::copy(filled_.begin() + 1, filled_.begin() + filled_count_, filled_.begin());
  --filled_count_;
  const bool corrupt = view_ == 0 && stream_->fault(FaultKind::corrupt, frame);
  if (corrupt || (view_ == 0 && stream_->fault(FaultKind::truncated, frame))) {
    ++free_;
    out.sequence = frame;
    last_error_ =
        name_ + ": buffer " + std::to_string(frame) + (corrupt ? " flagged as bad by the driver" : " came back short");
    return false;
  }
  const std::vector<std::uint8_t>& b = stream_->buffer(view_, frame);
  const auto t = std::chrono::duration_cast<std::chrono::nanoseconds>(capture_time(frame).time_since_epoch());
  out = {b.data(), b.size(), t.count(), frame, static_cast<int>(frame % static_cast<std::uint32_t>(buffers_))};
  return true;
}

void EmulatedCamera::requeue(const CapturedBuffer&) {
  free_ = std::min(free_ + 1, buffers_);
}

}  // namespace sh::platform

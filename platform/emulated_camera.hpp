#pragma once
#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "platform/capture_device.hpp"

// An emulated camera: a CaptureDevice that serves frames made at start-up the way a V4L2
// camera does, so that the capture sources above it run as they do on a board. Frames
// come at the camera's rate, stamped on CLOCK_MONOTONIC, into a few buffers: a frame that
// finds no buffer free (the reader is too slow) is dropped, a sequence gap. Faults come on
// a schedule. Nothing is allocated per frame.
namespace sh::platform {

// What goes wrong at a camera frame: frames counted from the start of the stream at the
// camera's rate, whether or not they were read.
enum class FaultKind {
  lost,       // the device goes away (DQBUF: ENODEV) and opens again only after `seconds`
  corrupt,    // the driver flags the buffer as bad
  truncated,  // the buffer comes back short
  step,       // the right camera of a pair drops the frame: its left partner has none
  hand_away,  // the scene without the hand: it has left the view, and comes back after
};

struct Fault {
  FaultKind kind = FaultKind::corrupt;
  std::uint32_t frame = 0;
  std::uint32_t frames = 1;  // frames in a row (all but lost)
  double seconds = 0;        // lost: how long the device stays away
  bool covers(FaultKind k, std::uint32_t f) const { return kind == k && f >= frame && f - frame < frames; }
};

// One KIND@FRAME[+COUNT] item: lost@300+2s, corrupt@500, truncated@510+3, step@700,
// hand-away@900+90. Throws sh::Error naming the item when it cannot read it.
Fault parse_fault(std::string_view item);

// What the cameras of one emulated stream share: their frames, made at start-up (whole
// buffers in the cameras' format: the scene, played forward and back, and the scene
// without the hand), the fault schedule, and the time of frame 0, set at the first read.
struct EmulatedStream {
  using Clock = std::chrono::steady_clock;
  struct View {
    std::vector<std::vector<std::uint8_t>> scene, away;
  };
  CaptureFormat format;     // each camera's
  std::vector<View> views;  // one per camera
  std::vector<Fault> faults;
  Clock::time_point epoch{};  // of frame 0; none until a camera is first read

  // The fault of `kind` that covers `frame`, or nullptr.
  const Fault* fault(FaultKind kind, std::uint32_t frame) const;
  // The buffer camera `view` sends as frame `frame`.
  const std::vector<std::uint8_t>& buffer(int view, std::uint32_t frame) const;
};

class EmulatedCamera final : public CaptureDevice {
 public:
  using Clock = EmulatedStream::Clock;
  static constexpr int kMaxBuffers = 8;
  // Camera `view` of `stream`, its frames `offset` after the stream's frame times.
  EmulatedCamera(std::shared_ptr<EmulatedStream> stream, int view, std::string name, std::chrono::microseconds offset,
                 int buffers = 4);
  void open() override;  // throws while a `lost` fault keeps the device away
  void close() override { open_ = false; }
  bool is_open() const override { return open_; }
  const CaptureFormat& format() const override { return stream_->format; }
  Dequeued dequeue(std::chrono::milliseconds timeout, CapturedBuffer& out) override;
  void requeue(const CapturedBuffer& buffer) override;
  const std::string& name() const override { return name_; }
  const std::string& last_error() const override { return last_error_; }
  void account(BufferList& buffers) const override {
    const EmulatedStream::View& v = stream_->views[static_cast<std::size_t>(view_)];
    buffers.add(name_ + ": pre-rendered frames", heap_bytes(v.scene) + heap_bytes(v.away));
  }

 private:
  Clock::time_point capture_time(std::uint32_t frame) const;
  std::uint32_t first_frame_from(Clock::time_point t) const;
  void capture_until(Clock::time_point now);
  void capture(std::uint32_t frame);
  bool take(CapturedBuffer& out);

  std::shared_ptr<EmulatedStream> stream_;
  int view_;
  std::string name_;
  std::chrono::microseconds offset_;
  int buffers_;
  Clock::duration period_;
  bool open_ = false;
  bool gone_ = false;  // a `lost` fault fired: every dequeue says lost until the reopen
  Clock::time_point away_until_{};
  std::uint32_t next_capture_ = 0;
  int free_ = 0;                                     // buffers queued empty
  std::array<std::uint32_t, kMaxBuffers> filled_{};  // frames waiting to be read, oldest first
  int filled_count_ = 0;
  std::string last_error_;
};

}  // namespace sh::platform

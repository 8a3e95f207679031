#pragma once
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "input/stereo_source.hpp"
#include "platform/capture_device.hpp"
#include "platform/mjpeg_decoder.hpp"

// Stereo frames from cameras: one side-by-side device, or two devices paired by their
// buffer timestamps. Both convert YUYV (or decode MJPEG) to RGB into frames sized at
// start-up (no buffer allocated per frame; libjpeg-turbo's own working memory aside) and
// keep the frame loop alive when a camera goes away. A frame that does not decode is
// counted as corrupt and skipped.
//
// A lost camera: next() returns nullptr only once `stop` is set (a camera has no end of
// stream). It waits up to `stall_timeout` for a frame; when none comes (camera gone, being reopened, or
// silent) it returns the last frame again with `stale` set, so the loop, the status line
// and the link keep running and the caller sees why in status(). The device is closed
// and reopened with a doubling back-off; a reopened device must give the same format.
// A camera that stays open but gives no good frame for `silence_timeout` (a stalled UVC
// stream, a sensor that hung) is treated as lost: closed and reopened the same way.
namespace sh::platform {

struct CaptureOptions {
  std::chrono::milliseconds stall_timeout{1000};
  std::chrono::milliseconds silence_timeout{3000};
  std::chrono::milliseconds first_backoff{250};
  std::chrono::milliseconds max_backoff{4000};
  double pairing_tolerance = 0.5;  // of a frame period: the widest left-right timestamp gap paired
  double fallback_fps = 30;        // the frame period's rate when the driver reports none
  // Set (by a signal's handler) to end a wait within `stop_poll`: next() gives nullptr.
  const std::atomic<bool>* stop = nullptr;
  std::chrono::milliseconds stop_poll{50};
};

struct CaptureCounters {
  std::uint32_t frames = 0;           // delivered fresh
  std::uint32_t stale = 0;            // delivered again, no fresh frame in time
  std::uint32_t dropped_camera = 0;   // sequence gaps: frames the driver dropped
  std::uint32_t dropped_pairing = 0;  // frames with no partner within the tolerance
  std::uint32_t corrupt = 0;          // buffers the driver flagged as bad
  std::uint32_t lost = 0;             // times a camera went away
  std::uint32_t reopens = 0;          // times it came back
};

// The seam for the rectification stage: applied to every fresh frame in place.
class FrameCorrection {
 public:
  virtual ~FrameCorrection() = default;
  virtual void apply(StereoFrame& frame) = 0;
  virtual void account(BufferList& /*buffers*/) const {}
};

// One camera kept streaming: reopened after a loss, its sequence gaps counted.
class KeptCamera {
 public:
  using Clock = std::chrono::steady_clock;
  // `counters` and `trouble` (the last loss, bad buffer or failed reopen) are the source's.
  KeptCamera(std::unique_ptr<CaptureDevice> device, const CaptureOptions& options, CaptureCounters& counters,
             std::string& trouble);
  // A buffer by `deadline` (true; give it back with release()) or none (false), also
  // when stopped.
  bool next(Clock::time_point deadline, CapturedBuffer& out);
  void release(const CapturedBuffer& buffer) { device_->requeue(buffer); }
  const CaptureFormat& format() const { return format_; }
  const std::string& status() const { return status_; }
  std::size_t mapped_bytes() const { return device_->mapped_bytes(); }
  void account(BufferList& buffers) const { device_->account(buffers); }

 private:
  void note_sequence(std::uint32_t sequence);  // counts the gap before it as the camera's drops
  void lose(Clock::time_point now, const std::string& why);
  bool silent_too_long(Clock::time_point now) const { return now - last_good_ >= options_.silence_timeout; }
  void try_reopen(Clock::time_point now);
  // `deadline`, or sooner while a stop may come.
  Clock::time_point wake_by(Clock::time_point deadline, Clock::time_point now) const;

  std::unique_ptr<CaptureDevice> device_;
  CaptureOptions options_;
  CaptureCounters& counters_;
  std::string& trouble_;
  CaptureFormat format_;
  std::string status_;
  Clock::time_point retry_at_{};
  Clock::time_point last_good_;  // the last good frame, or the last open
  std::chrono::milliseconds backoff_;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
};

class CaptureSource : public StereoSource {
 public:
  int width() const override { return frame_.left.width; }
  int height() const override { return frame_.left.height; }
  const CaptureCounters& counters() const { return counters_; }
  // Lost from a loss until the reopen; stalled while frames are stale; the trouble is
  // status(), or for a stale frame that no camera explains (silent, or frames that did
  // not decode or pair) that no fresh frame came in time.
  SourceHealth health() const override;
  // Empty while streaming; else what went wrong, naming the device (the status line's and
  // the link's status message's text).
  virtual const std::string& status() const = 0;
  // The last loss, bad buffer or failed reopen, kept after the camera recovers (which may
  // happen within one next()): with the counters, what a report shows.
  const std::string& last_trouble() const { return trouble_; }
  // What each device agreed to, for the start-up report.
  virtual std::string describe_format() const = 0;
  // The drivers' buffers mapped into the process (the memory report's camera part).
  virtual std::size_t mapped_bytes() const = 0;
  void set_correction(FrameCorrection* correction) { correction_ = correction; }
  void account(BufferList& buffers) const override { frame_.account(buffers); }

 protected:
  explicit CaptureSource(const CaptureOptions& options);
  void size_frame(int view_width, int height);
  const StereoFrame* fresh(std::int64_t timestamp_ns);
  // The last frame again, or nullptr when stopped.
  const StereoFrame* stale();
  bool stopped() const { return options_.stop && *options_.stop; }
  // Throws for a pixel format that is not converted (YUYV and MJPEG are).
  void prepare_conversion(const CaptureFormat& format);
  // The whole of `buffer` into `out` (its size) as RGB; false, counted and kept as the
  // trouble, when it does not decode.
  bool decode(const CapturedBuffer& buffer, const CaptureFormat& format, ImageU8& out);

  CaptureOptions options_;
  CaptureCounters counters_;
  std::string trouble_;
  std::string no_fresh_frame_;  // the trouble of a stale frame that no camera explains
  StereoFrame frame_;
  FrameCorrection* correction_ = nullptr;
  std::unique_ptr<MjpegDecoder> mjpeg_;
};

// One device whose frames hold the left view in their left half, the right in the right.
class SideBySideSource final : public CaptureSource {
 public:
  // Opens the device (throws sh::Error naming it and what it could not give).
  SideBySideSource(std::unique_ptr<CaptureDevice> device, const CaptureOptions& options = {});
  const StereoFrame* next() override;
  const std::string& status() const override { return camera_.status(); }
  std::string describe_format() const override;
  std::size_t mapped_bytes() const override { return camera_.mapped_bytes(); }
  void account(BufferList& buffers) const override {
    CaptureSource::account(buffers);
    buffers.add("decoded side-by-side frame", whole_);
    camera_.account(buffers);
  }

 private:
  bool split(const CapturedBuffer& buffer);

  KeptCamera camera_;
  ImageU8 whole_;  // a decoded MJPEG frame before the split
};

// Two devices of the same format, paired by timestamp.
class PairedSource final : public CaptureSource {
 public:
  PairedSource(std::unique_ptr<CaptureDevice> left, std::unique_ptr<CaptureDevice> right,
               const CaptureOptions& options = {});
  const StereoFrame* next() override;
  const std::string& status() const override;
  std::string describe_format() const override;
  std::size_t mapped_bytes() const override { return left_.mapped_bytes() + right_.mapped_bytes(); }
  void account(BufferList& buffers) const override {
    CaptureSource::account(buffers);
    left_.account(buffers);
    right_.account(buffers);
  }
  // The last pair's left minus right timestamp.
  std::int64_t last_gap_ns() const { return last_gap_ns_; }

 private:
  // Holds a left and a right buffer within the tolerance, or false at `deadline`.
  bool take_pair(KeptCamera::Clock::time_point deadline);

  KeptCamera left_, right_;
  CapturedBuffer left_buffer_, right_buffer_;
  bool holding_left_ = false, holding_right_ = false;
  std::int64_t tolerance_ns_ = 0;
  std::int64_t last_gap_ns_ = 0;
};

// --input v4l2:PATH (a side-by-side device; `width` x `height` is the whole frame) or
// v4l2:LEFT,RIGHT (two devices of that size each), `pixel_format` at `fps`. Throws
// sh::Error naming the device and what it could not give.
std::unique_ptr<CaptureSource> open_v4l2_source(std::string_view devices, std::uint32_t pixel_format, int width,
                                                int height, double fps, const CaptureOptions& options = {});

}  // namespace sh::platform

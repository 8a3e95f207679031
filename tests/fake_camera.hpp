#pragma once
// A scripted CaptureDevice: YUYV frames with given timestamps and sequence numbers, losses
// and failed reopens, from buffers made at construction (no allocation per frame).
#include <turbojpeg.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "platform/capture_device.hpp"

namespace sh::test {

// An RGB image as a 4:2:2 JPEG, as an MJPEG camera sends it.
inline std::vector<std::uint8_t> jpeg_of(std::vector<std::uint8_t> rgb, int width, int height, int quality = 90) {
  tjhandle h = tjInitCompress();
  unsigned char* jpeg = nullptr;
  unsigned long bytes = 0;
  tjCompress2(h, rgb.data(), width, width * 3, height, TJPF_RGB, &jpeg, &bytes, TJSAMP_422, quality, 0);
  std::vector<std::uint8_t> out(jpeg, jpeg + bytes);
  tjFree(jpeg);
  tjDestroy(h);
  return out;
}

class FakeCamera final : public platform::CaptureDevice {
 public:
  enum class Kind { frame, corrupt, lost, silent };
  struct Event {
    Kind kind = Kind::frame;
    std::int64_t timestamp_ns = 0;
    std::uint32_t sequence = 0;
  };

  FakeCamera(std::string name, int width, int height, std::uint8_t left_luma = 235, std::uint8_t right_luma = 16)
      : name_(std::move(name)), pixels_(std::size_t(width) * height * 2) {
    format_ = {platform::kYuyv, width, height, width * 2, 30, "fake", "fake camera"};
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        std::uint8_t* p = &pixels_[(std::size_t(y) * width + x) * 2];
        p[0] = x < width / 2 ? left_luma : right_luma;
        p[1] = 128;  // U or V: grey
      }
  }

  // Every frame is `payload`, a compressed frame of `pixel_format`.
  FakeCamera(std::string name, int width, int height, std::uint32_t pixel_format, std::vector<std::uint8_t> payload)
      : name_(std::move(name)), pixels_(std::move(payload)) {
    format_ = {pixel_format, width, height, 0, 30, "fake", "fake camera"};
  }

  // Events are played in order; when none are left, frames follow one period apart.
  std::deque<Event> script;
  int failing_opens = 0;  // opens that throw before one succeeds
  int opens = 0;
  int requeued = 0;

  void open() override {
    ++opens;
    if (failing_opens > 0) {
      --failing_opens;
      throw Error(name_ + ": cannot open: No such file or directory");
    }
    open_ = true;
  }
  void close() override { open_ = false; }
  bool is_open() const override { return open_; }
  const platform::CaptureFormat& format() const override { return format_; }
  platform::Dequeued dequeue(std::chrono::milliseconds timeout, platform::CapturedBuffer& out) override {
    if (script.empty()) script.push_back({Kind::frame, next_ts_, next_seq_});
    const Event e = script.front();
    script.pop_front();
    next_ts_ = e.timestamp_ns + 33'333'333;
    next_seq_ = e.sequence + 1;
    switch (e.kind) {
      case Kind::frame:
        out = {pixels_.data(), pixels_.size(), e.timestamp_ns, e.sequence, 0};
        return platform::Dequeued::frame;
      case Kind::corrupt:
        out.sequence = e.sequence;
        last_error_ = name_ + ": buffer flagged as bad by the driver";
        return platform::Dequeued::corrupt;
      case Kind::lost: last_error_ = name_ + ": VIDIOC_DQBUF: No such device"; return platform::Dequeued::lost;
      case Kind::silent: break;
    }
    std::this_thread::sleep_for(timeout);
    return platform::Dequeued::timeout;
  }
  void requeue(const platform::CapturedBuffer&) override { ++requeued; }
  const std::string& name() const override { return name_; }
  const std::string& last_error() const override { return last_error_; }

 private:
  std::string name_;
  std::vector<std::uint8_t> pixels_;
  platform::CaptureFormat format_;
  bool open_ = false;
  std::string last_error_;
  std::int64_t next_ts_ = 0;
  std::uint32_t next_seq_ = 0;
};

}  // namespace sh::test

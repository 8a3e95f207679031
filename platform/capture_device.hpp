#pragma once
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/buffer_list.hpp"

// A camera behind a small interface: V4L2 on the board (platform/v4l2_device.hpp), a fake
// in the tests, so the sources above it are tested without a device.
namespace sh::platform {

// fourcc codes as V4L2 spells them.
constexpr std::uint32_t fourcc(char a, char b, char c, char d) {
  return static_cast<std::uint32_t>(a) | static_cast<std::uint32_t>(b) << 8 | static_cast<std::uint32_t>(c) << 16 |
         static_cast<std::uint32_t>(d) << 24;
}
constexpr std::uint32_t kYuyv = fourcc('Y', 'U', 'Y', 'V');
constexpr std::uint32_t kMjpeg = fourcc('M', 'J', 'P', 'G');
std::string fourcc_name(std::uint32_t code);

// What the configuration asks of a camera.
struct CaptureRequest {
  std::string path;
  std::uint32_t pixel_format = kYuyv;
  int width = 1280;
  int height = 720;
  double fps = 30;
  int buffers = 4;
};

// What the device agreed to.
struct CaptureFormat {
  std::uint32_t pixel_format = 0;
  int width = 0;
  int height = 0;
  int stride = 0;  // bytes per row; 0 for compressed frames
  double fps = 0;  // 0: the driver does not say
  std::string driver, card;
};
std::string describe(const CaptureFormat& format);

// One filled buffer, owned by the device until requeue().
struct CapturedBuffer {
  const std::uint8_t* data = nullptr;
  std::size_t bytes = 0;
  std::int64_t timestamp_ns = 0;  // CLOCK_MONOTONIC
  std::uint32_t sequence = 0;
  int index = -1;
};

enum class Dequeued {
  frame,    // `out` holds a buffer: requeue it
  timeout,  // nothing within the timeout
  corrupt,  // the driver flagged a buffer as bad (`out.sequence` is its); already requeued
  lost,     // the device is gone (unplugged, I/O error): close it and open again
};

class CaptureDevice {
 public:
  virtual ~CaptureDevice() = default;
  // Opens, negotiates and starts streaming. Throws sh::Error naming the device and what
  // it could not give.
  virtual void open() = 0;
  virtual void close() = 0;
  virtual bool is_open() const = 0;
  virtual const CaptureFormat& format() const = 0;
  virtual Dequeued dequeue(std::chrono::milliseconds timeout, CapturedBuffer& out) = 0;
  virtual void requeue(const CapturedBuffer& buffer) = 0;
  virtual const std::string& name() const = 0;
  // Why the last dequeue() said lost or corrupt.
  virtual const std::string& last_error() const = 0;
  // The driver's buffers mapped into the process while open (not on the heap).
  virtual std::size_t mapped_bytes() const { return 0; }
  // Heap buffers it holds (an emulated camera's frames; a real one's are mapped).
  virtual void account(BufferList& /*buffers*/) const {}
};

}  // namespace sh::platform

#pragma once
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "platform/capture_device.hpp"
#include "platform/stereo_capture.hpp"

// libcamera capture: CSI sensors on a Raspberry Pi (and UVC cameras) through libcamera's
// pipeline handlers. Built with STEREOHAND_LIBCAMERA (the default); without it every
// function here throws or reports that the build has no libcamera. libcamera's types stay
// in the .cpp, so nothing else depends on its headers.
namespace sh::platform {

// libcamera allows one CameraManager per process: every camera shares this one.
class LibcameraManager;

// One camera of the manager. Buffers come from libcamera's FrameBufferAllocator and are
// mapped at open(); one Request per buffer cycles between the camera and us, so nothing
// of ours is allocated per frame. Timestamps are the sensor's (controls::SensorTimestamp:
// start of exposure), moved from CLOCK_BOOTTIME to CLOCK_MONOTONIC like the V4L2 source's;
// the buffer's when the pipeline gives none.
class LibcameraDevice final : public CaptureDevice {
 public:
  // `request.path` is the camera's libcamera id.
  LibcameraDevice(std::shared_ptr<LibcameraManager> manager, CaptureRequest request);
  ~LibcameraDevice() override;
  LibcameraDevice(const LibcameraDevice&) = delete;
  LibcameraDevice& operator=(const LibcameraDevice&) = delete;

  void open() override;
  void close() override;
  bool is_open() const override;
  const CaptureFormat& format() const override { return format_; }
  Dequeued dequeue(std::chrono::milliseconds timeout, CapturedBuffer& out) override;
  void requeue(const CapturedBuffer& buffer) override;
  const std::string& name() const override { return request_.path; }
  const std::string& last_error() const override { return last_error_; }
  std::size_t mapped_bytes() const override;

 private:
  struct State;
  void map_buffers();
  void start();

  std::shared_ptr<LibcameraManager> manager_;
  CaptureRequest request_;
  CaptureFormat format_;
  std::string last_error_;
  std::unique_ptr<State> state_;
};

// What `stereohand cameras` prints of one libcamera camera.
struct LibcameraInfo {
  std::string id, model;
  std::vector<std::string> formats;  // "YUYV 64x64..1920x1080" per pixel format
};
struct LibcameraList {
  std::string version;  // the library's, at run time
  std::vector<LibcameraInfo> cameras;
  std::string error;  // why none could be listed (a build without libcamera, a failed start)
};
LibcameraList list_libcameras();

// --input libcamera:A,B (two cameras, paired by sensor timestamp; `width` x `height` each)
// or libcamera:A (one side-by-side camera; the whole frame). A and B are indices into
// libcamera's camera list or camera ids. Throws sh::Error when no camera is found, an
// index or id names none, or a camera cannot give the format.
std::unique_ptr<CaptureSource> open_libcamera_source(std::string_view cameras, std::uint32_t pixel_format, int width,
                                                     int height, double fps, const CaptureOptions& options = {});

}  // namespace sh::platform

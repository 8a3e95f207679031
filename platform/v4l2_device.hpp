#pragma once
#include <array>
#include <string>
#include <vector>

#include "platform/capture_device.hpp"

// V4L2 capture: single-planar video capture nodes streaming into mmap buffers set up at
// open(); nothing is allocated per frame.
namespace sh::platform {

class V4l2Device final : public CaptureDevice {
 public:
  explicit V4l2Device(CaptureRequest request);
  ~V4l2Device() override;
  V4l2Device(const V4l2Device&) = delete;
  V4l2Device& operator=(const V4l2Device&) = delete;

  void open() override;
  void close() override;
  bool is_open() const override { return fd_ >= 0; }
  const CaptureFormat& format() const override { return format_; }
  Dequeued dequeue(std::chrono::milliseconds timeout, CapturedBuffer& out) override;
  void requeue(const CapturedBuffer& buffer) override;
  const std::string& name() const override { return request_.path; }
  const std::string& last_error() const override { return last_error_; }
  std::size_t mapped_bytes() const override;
  // The open device's descriptor, for tests that drive its controls.
  int fd() const { return fd_; }

 private:
  struct Mapping {
    void* start = nullptr;
    std::size_t length = 0;
  };
  void check_capture_device();
  void negotiate_format();
  void negotiate_frame_rate();
  void map_buffers();
  void start_streaming();
  Dequeued lose(const char* what);

  CaptureRequest request_;
  CaptureFormat format_;
  int fd_ = -1;
  std::vector<Mapping> mappings_;
  std::string last_error_;
};

// What `stereohand cameras` prints of one /dev/video* node.
struct CameraInfo {
  std::string path, driver, card;
  bool capture = false;  // a single-planar streaming video capture node
  std::string error;     // why it could not be queried
  struct Format {
    std::string fourcc, description;
    std::vector<std::string> sizes;  // "1280x720 @ 30, 15 fps" or a range "16x16..4096x2160"
  };
  std::vector<Format> formats;
};
CameraInfo query_camera(const std::string& path);
// Every /dev/video* node, in numeric order.
std::vector<std::string> video_device_paths(const std::string& dir = "/dev");

}  // namespace sh::platform

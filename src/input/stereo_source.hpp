#pragma once
#include <array>
#include <cstdint>
#include <string_view>

#include "core/buffer_list.hpp"
#include "core/hand_joints.hpp"
#include "image/image.hpp"

namespace sh {

// One rectified stereo frame and whatever ground truth the source knows.
struct StereoFrame {
  int index = 0;
  std::int64_t timestamp_ns = 0;  // capture time
  ImageU8 left, right;            // RGB
  bool stale = false;             // a camera's last frame again: no fresh one came in time
  bool has_joints = false;
  HandJoints joints{};
  bool has_depth = false;
  ImageU16 depth_mm;  // active depth sensor's view, 0 = no reading
  bool has_mask = false;
  ImageU8 mask;  // 255 where the left image shows the hand
  bool has_disparity = false;
  ImageF32 disparity;  // exact left-view disparity (px)
  bool has_pose = false;
  std::array<float, 26> pose{};  // generator's pose parameters (synth/hand.hpp)
  float hand_scale = 1.0f;

  void account(BufferList& buffers) const {
    buffers.add("frame pair", heap_bytes(left) + heap_bytes(right));
    buffers.add("frame truth", heap_bytes(depth_mm) + heap_bytes(mask) + heap_bytes(disparity));
  }
};

// Frames a source lost before handing them on, since it started.
struct SourceDrops {
  std::uint32_t camera = 0;   // the driver's sequence gaps
  std::uint32_t pairing = 0;  // a side without its partner
};

// What the source's camera is doing: the last frame came fresh, no fresh frame came in
// time (the camera still open), or a camera went away and is being reopened. `none`:
// the source is no camera (files, generated scenes).
enum class CameraState : std::uint8_t { streaming, stalled, lost, none };

// A source's health since it started, as the status line and the link report it.
struct SourceHealth {
  SourceDrops drops;
  CameraState camera = CameraState::none;
  std::uint32_t losses = 0;   // times a camera went away
  std::uint32_t reopens = 0;  // times it came back
  // What is wrong now, empty while streaming: the source's own text, valid until its
  // next next().
  std::string_view trouble;
};

// Every frame source (replayed files, generated scenes, cameras) behind one interface.
// The source owns the frame it returns and reuses it for the next one.
class StereoSource {
 public:
  virtual ~StereoSource() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual SourceHealth health() const { return {}; }  // files and generated scenes: no camera
  // The next frame, or nullptr at the end. Throws sh::Error on unreadable input.
  virtual const StereoFrame* next() = 0;
  // The buffers the source sized when it opened (those that hold none list nothing).
  virtual void account(BufferList& /*buffers*/) const {}
};

}  // namespace sh

// Runs inside the VM (tools/vm/vivid.sh) against the kernel's vivid driver: our V4L2
// capture and the stereo sources over it, one check per command. Prints one line of
// figures per check; exits 0 when the check held, 1 otherwise.
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "platform/stereo_capture.hpp"
#include "platform/v4l2_device.hpp"
#include "simd/colour.hpp"

namespace {

using namespace sh::platform;
using namespace std::chrono_literals;

constexpr int kWidth = 640, kHeight = 360, kFps = 30;
// The ZED / ELP side-by-side size, from vivid's HDMI input (its webcam has fixed sizes).
constexpr int kWideWidth = 2560, kWideHeight = 720;

int failed(const std::string& why) {
  std::printf("FAIL %s\n", why.c_str());
  return 1;
}

CaptureRequest request(const std::string& path, int width = kWidth, int height = kHeight) {
  CaptureRequest r;
  r.path = path;
  r.width = width;
  r.height = height;
  r.fps = kFps;
  return r;
}

std::unique_ptr<CaptureDevice> device(const std::string& path, int width = kWidth, int height = kHeight) {
  return std::make_unique<V4l2Device>(request(path, width, height));
}

CaptureOptions options() {
  CaptureOptions o;
  o.stall_timeout = 2000ms;  // TCG is slow
  o.first_backoff = 100ms;
  o.max_backoff = 400ms;
  return o;
}

// Sets one of vivid's controls (found by name; 1 presses a button) through a second
// descriptor of the device.
bool set_control(const std::string& path, const char* name, int value) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) return false;
  v4l2_queryctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  bool set = false;
  while (!set && ::ioctl(fd, VIDIOC_QUERYCTRL, &q) == 0) {
    if (std::strcmp(reinterpret_cast<const char*>(q.name), name) == 0) {
      v4l2_control c{q.id, value};
      set = ::ioctl(fd, VIDIOC_S_CTRL, &c) == 0;
      if (!set) std::printf("setting '%s': %s\n", name, std::strerror(errno));
    }
    q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  ::close(fd);
  if (!set) std::printf("no control '%s' on %s\n", name, path.c_str());
  return set;
}

// N frames straight from the device: format, size, count, rising timestamps and sequences.
int stream(const std::string& path, int frames) {
  V4l2Device d(request(path));
  d.open();
  const CaptureFormat& f = d.format();
  std::printf("negotiated: %s, stride %d\n", describe(f).c_str(), f.stride);
  if (f.pixel_format != kYuyv || f.width != kWidth || f.height != kHeight || f.fps != kFps)
    return failed("not the format asked for");
  std::int64_t first = 0, last = 0;
  std::uint32_t first_seq = 0, last_seq = 0;
  int restarts = 0;
  for (int i = 0; i < frames; ++i) {
    CapturedBuffer b;
    const Dequeued r = d.dequeue(3000ms, b);
    if (r != Dequeued::frame) return failed("frame " + std::to_string(i) + ": " + d.last_error());
    if (b.bytes != std::size_t(f.stride) * f.height) return failed("a buffer of " + std::to_string(b.bytes) + " bytes");
    if (i > 0 && b.timestamp_ns <= last)
      return failed("timestamps do not rise at frame " + std::to_string(i) + ": " + std::to_string(last) +
                    " ns, then " + std::to_string(b.timestamp_ns) + " ns");
    // Under a loaded TCG host vivid sometimes numbers its second buffer 0 again.
    if (i > 0 && b.sequence <= last_seq && ++restarts > 1) return failed("the sequence numbers restart twice");
    if (i == 0) first = b.timestamp_ns, first_seq = b.sequence;
    last = b.timestamp_ns;
    last_seq = b.sequence;
    d.requeue(b);
  }
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  const double behind_s = (std::int64_t{now.tv_sec} * 1'000'000'000 + now.tv_nsec - last) / 1e9;
  std::printf(
      "stream: %d frames, sequences %u..%u (%d restart), mean period %.1f ms, last stamp %.3f s before now "
      "(monotonic)\n",
      frames, first_seq, last_seq, restarts, (last - first) / 1e6 / (frames - 1), behind_s);
  // vivid stamps a frame with its nominal time, which may lead the clock by a frame.
  return behind_s > -1 && behind_s < 5 ? 0 : failed("the timestamps are not CLOCK_MONOTONIC's");
}

int side_by_side(const std::string& path, int frames) {
  SideBySideSource s(device(path), options());
  std::printf("side-by-side: %s\n", s.describe_format().c_str());
  if (s.width() != kWidth / 2 || s.height() != kHeight) return failed("not two halves");
  std::int64_t last = 0;
  for (int i = 0; i < frames; ++i) {
    const sh::StereoFrame* f = s.next();
    if (f->stale) return failed("stale frame " + std::to_string(i) + ": " + s.status());
    if (i > 0 && f->timestamp_ns <= last) return failed("timestamps do not rise");
    last = f->timestamp_ns;
  }
  std::printf("side-by-side: %u frames, %u dropped by the camera\n", s.counters().frames, s.counters().dropped_camera);
  return s.counters().frames == unsigned(frames) ? 0 : failed("frame count");
}

int paired(const std::string& left, const std::string& right, int frames) {
  PairedSource s(device(left), device(right), options());
  std::printf("paired: %s\n", s.describe_format().c_str());
  std::int64_t widest = 0;
  for (int i = 0; i < frames; ++i) {
    if (s.next()->stale) return failed("stale pair " + std::to_string(i) + ": " + s.status());
    widest = std::max(widest, std::abs(s.last_gap_ns()));
  }
  const CaptureCounters& c = s.counters();
  std::printf("paired: %u pairs, widest gap %.2f ms (tolerance %.2f ms), %u unpaired, %u dropped by the cameras\n",
              c.frames, widest / 1e6, 500.0 / kFps, c.dropped_pairing, c.dropped_camera);
  return widest * kFps <= 500'000'000 ? 0 : failed("a pair beyond the tolerance");
}

// A descriptor of a device node, closed when it goes.
struct Node {
  explicit Node(const std::string& path) : fd(::open(path.c_str(), O_RDWR | O_NONBLOCK)) {
    if (fd < 0) throw sh::Error(path + ": cannot open: " + std::strerror(errno));
  }
  ~Node() { ::close(fd); }
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;
  const int fd;
};

// 2560x720 at 30 fps as HDMI timings. vivid takes custom timings only as CVT or GTF ones:
// it derives them again from the total lines, the line rate and the vsync length
// (v4l2_detect_cvt) and refuses them when the size it gets differs (EINVAL for vsync 5,
// which means 16:9). Only CVT's reduced blanking v2 (vsync 8 lines, hsync positive) leaves
// the width free; its 80 pixels and 15 lines of blanking make 2640 x 735 at 58.212 MHz:
// exactly 30 fps.
v4l2_dv_timings wide_timings() {
  v4l2_dv_timings t{};
  t.type = V4L2_DV_BT_656_1120;
  v4l2_bt_timings& bt = t.bt;
  bt.width = kWideWidth;
  bt.height = kWideHeight;
  bt.polarities = V4L2_DV_HSYNC_POS_POL;
  bt.pixelclock = 58'212'000;
  bt.hfrontporch = 8;
  bt.hsync = 32;
  bt.hbackporch = 40;
  bt.vfrontporch = 1;
  bt.vsync = 8;
  bt.vbackporch = 6;
  bt.standards = V4L2_DV_BT_STD_CVT;
  bt.flags = V4L2_DV_FL_REDUCED_BLANKING;
  return t;
}

// The node's first input (or output) that takes DV timings: its HDMI one.
std::uint32_t hdmi_connector(const Node& node, const std::string& path, bool output) {
  for (std::uint32_t i = 0;; ++i) {
    v4l2_input in{};
    v4l2_output out{};
    in.index = out.index = i;
    if (ioctl(node.fd, output ? VIDIOC_ENUMOUTPUT : VIDIOC_ENUMINPUT, output ? static_cast<void*>(&out) : &in) != 0)
      throw sh::Error(path + " has no HDMI " + (output ? "output" : "input"));
    if (output ? out.capabilities & V4L2_OUT_CAP_DV_TIMINGS : in.capabilities & V4L2_IN_CAP_DV_TIMINGS) return i;
  }
}

// The node's HDMI input (or output) selected, at wide_timings(); throws sh::Error saying
// what the node refused.
void select_wide_hdmi(const std::string& path, bool output) {
  const Node node(path);
  std::uint32_t index = hdmi_connector(node, path, output);
  if (ioctl(node.fd, output ? VIDIOC_S_OUTPUT : VIDIOC_S_INPUT, &index) != 0)
    throw sh::Error(path + ": selecting the HDMI connector: " + std::strerror(errno));
  v4l2_dv_timings t = wide_timings();
  if (ioctl(node.fd, VIDIOC_S_DV_TIMINGS, &t) != 0)
    throw sh::Error(path + ": VIDIOC_S_DV_TIMINGS 2560x720: " + std::strerror(errno));
  if (ioctl(node.fd, VIDIOC_G_DV_TIMINGS, &t) != 0 || t.bt.width != kWideWidth || t.bt.height != kWideHeight)
    throw sh::Error(path + " did not keep the 2560x720 timings");
  const std::uint32_t w = V4L2_DV_BT_FRAME_WIDTH(&t.bt), h = V4L2_DV_BT_FRAME_HEIGHT(&t.bt);
  std::printf("%s: HDMI %s %u, %ux%u (%ux%u in all) at %.3f MHz: %.3f fps\n", path.c_str(), output ? "output" : "input",
              index, t.bt.width, t.bt.height, w, h, t.bt.pixelclock / 1e6, t.bt.pixelclock / (double(w) * h));
}

// vivid's HDMI capture at 2560x720, its video looped from the output or vivid's own
// pattern. vivid draws its OSD text (counters, control values) over looped video too: off.
void prepare_wide_capture(const std::string& path, bool loop) {
  select_wide_hdmi(path, false);
  if (!set_control(path, "Loop Video", loop) || !set_control(path, "OSD Text Mode", 2 /* None */))
    throw sh::Error(path + ": vivid's loop or OSD control is missing");
}

// The known side-by-side frame, YUYV: luma in diagonal ramps stepping 3 a pixel and 5 a
// row, so that an offset of a pixel or a row shows; the left view reddish, the right
// bluish, their chroma varying along rows and columns.
std::vector<std::uint8_t> known_frame() {
  const int half = kWideWidth / 2;
  std::vector<std::uint8_t> f(std::size_t(kWideWidth) * 2 * kWideHeight);
  for (int y = 0; y < kWideHeight; ++y)
    for (int x = 0; x < kWideWidth; x += 2) {
      const int side = x / half, u = x % half;
      auto luma = [&](int v) { return std::uint8_t(16 + (3 * v + 5 * y + 110 * side) % 220); };
      std::uint8_t* p = &f[(std::size_t(y) * kWideWidth + x) * 2];
      p[0] = luma(u);
      p[1] = std::uint8_t(side ? 170 + (u / 2) % 48 : 60 + (y / 4) % 48);  // U
      p[2] = luma(u + 1);
      p[3] = std::uint8_t(side ? 70 + (y / 4) % 48 : 170 + (u / 2) % 48);  // V
    }
  return f;
}

// A view of the known frame as RGB: what SideBySideSource must make of it.
sh::ImageU8 expected_view(const std::vector<std::uint8_t>& frame, int side) {
  sh::ImageU8 view(kWideWidth / 2, kWideHeight, 3);
  for (int y = 0; y < kWideHeight; ++y)
    sh::simd::yuyv_to_rgb_scalar(&frame[(std::size_t(y) * kWideWidth + side * view.width) * 2], view.width,
                                 view.row(y));
  return view;
}

// vivid's HDMI output showing one frame: its buffers hold it, queued once. vivid's output
// thread never takes back the last buffer pending ("this makes video loopback possible"),
// so the frame stays on the output while it streams.
class FrameOutput {
 public:
  FrameOutput(const std::string& path, const std::vector<std::uint8_t>& frame) : path_(path), node_(path) {
    v4l2_format f{};
    f.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    f.fmt.pix.width = kWideWidth;
    f.fmt.pix.height = kWideHeight;
    f.fmt.pix.pixelformat = kYuyv;
    f.fmt.pix.field = V4L2_FIELD_NONE;
    if (ioctl(node_.fd, VIDIOC_S_FMT, &f) != 0 || f.fmt.pix.width != kWideWidth || f.fmt.pix.height != kWideHeight ||
        f.fmt.pix.bytesperline != 2 * kWideWidth)
      throw sh::Error(path + " does not take YUYV 2560x720 unpadded");
    v4l2_requestbuffers req{};
    req.count = 2;
    req.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    req.memory = V4L2_MEMORY_MMAP;
    expect(ioctl(node_.fd, VIDIOC_REQBUFS, &req) == 0, "VIDIOC_REQBUFS");
    for (std::uint32_t i = 0; i < req.count; ++i) {
      v4l2_buffer b = buffer(i);
      expect(ioctl(node_.fd, VIDIOC_QUERYBUF, &b) == 0 && b.length >= frame.size(), "VIDIOC_QUERYBUF");
      void* p = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, node_.fd, b.m.offset);
      expect(p != MAP_FAILED, "mmap");
      maps_.emplace_back(p, b.length);
      std::memcpy(p, frame.data(), frame.size());
      b.bytesused = std::uint32_t(frame.size());
      expect(ioctl(node_.fd, VIDIOC_QBUF, &b) == 0, "VIDIOC_QBUF");
    }
    int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    expect(ioctl(node_.fd, VIDIOC_STREAMON, &type) == 0, "VIDIOC_STREAMON");
  }
  // Unmapped here; closing the node then stops the stream.
  ~FrameOutput() {
    for (auto [p, length] : maps_) ::munmap(p, length);
  }
  FrameOutput(const FrameOutput&) = delete;
  FrameOutput& operator=(const FrameOutput&) = delete;

 private:
  static v4l2_buffer buffer(std::uint32_t index) {
    v4l2_buffer b{};
    b.index = index;
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    return b;
  }
  void expect(bool ok, const char* what) const {
    if (!ok) throw sh::Error(path_ + ": " + what + ": " + std::strerror(errno));
  }

  std::string path_;
  Node node_;
  std::vector<std::pair<void*, std::size_t>> maps_;
};

// Values of `got` that differ from `want`: counted, the widest difference kept.
void tally(const sh::ImageU8& got, const sh::ImageU8& want, std::size_t& differing, int& widest) {
  for (std::size_t i = 0; i < want.pixels.size(); ++i) {
    const int d = std::abs(int(got.pixels[i]) - int(want.pixels[i]));
    differing += d != 0;
    widest = std::max(widest, d);
  }
}

// The known frame through vivid's loop_video, from its HDMI output into its HDMI capture
// and our side-by-side split: each view must be its half converted, to the value (no
// tolerance). vivid copies the output's lines as they are when nothing scales
// (vivid_copy_buffer: no range or colour conversion; the capture is only labelled with the
// output's colorimetry), so any difference is ours: a wrong split, offset or conversion.
int loopback(const std::string& capture, const std::string& output, int frames) {
  const std::vector<std::uint8_t> known = known_frame();
  prepare_wide_capture(capture, true);
  select_wide_hdmi(output, true);
  FrameOutput out(output, known);
  SideBySideSource s(device(capture, kWideWidth, kWideHeight), options());
  std::printf("loopback: %s\n", s.describe_format().c_str());
  const sh::ImageU8 left = expected_view(known, 0), right = expected_view(known, 1);
  std::size_t differing = 0;
  int widest = 0;
  for (int i = 0; i < frames; ++i) {
    const sh::StereoFrame* f = s.next();
    if (f->stale) return failed("stale frame " + std::to_string(i) + ": " + s.status());
    tally(f->left, left, differing, widest);
    tally(f->right, right, differing, widest);
  }
  std::printf("loopback: %d frames, %zu of %zu RGB values differ from the known frame's, by at most %d\n", frames,
              differing, 2 * left.pixels.size() * frames, widest);
  return differing == 0 ? 0 : failed("the captured views are not the known frame's halves");
}

// A ZED-type side-by-side frame: 2560x720 from vivid's HDMI input at 30 fps, split into
// two 1280x720 views, every frame fresh, the timestamps rising.
int wide(const std::string& path, int frames) {
  prepare_wide_capture(path, false);
  SideBySideSource s(device(path, kWideWidth, kWideHeight), options());
  std::printf("wide: %s\n", s.describe_format().c_str());
  if (s.width() != kWideWidth / 2 || s.height() != kWideHeight) return failed("not two 1280x720 views");
  std::int64_t first = 0, last = 0;
  for (int i = 0; i < frames; ++i) {
    const sh::StereoFrame* f = s.next();
    if (f->stale) return failed("stale frame " + std::to_string(i) + ": " + s.status());
    if (i > 0 && f->timestamp_ns <= last) return failed("timestamps do not rise at frame " + std::to_string(i));
    if (i == 0) first = f->timestamp_ns;
    last = f->timestamp_ns;
  }
  const CaptureCounters& c = s.counters();
  std::printf("wide: %u frames, mean period %.1f ms, %u dropped by the camera\n", c.frames,
              (last - first) / 1e6 / (frames - 1), c.dropped_camera);
  return c.frames == unsigned(frames) ? 0 : failed("frame count");
}

// What `stereohand cameras` prints of the node: vivid's driver, YUYV among its formats,
// 640x360 among YUYV's sizes with 30 fps among its rates.
int cameras(const std::string& path) {
  const CameraInfo c = query_camera(path);
  bool found = false;
  for (const CameraInfo::Format& f : c.formats)
    for (const std::string& size : f.sizes)
      found |= f.fourcc == "YUYV" && size.starts_with("640x360 @") && size.find(" 30,") != std::string::npos;
  std::printf("cameras: %s: %s, driver %s, %zu formats; YUYV 640x360 at 30 fps listed: %s\n", path.c_str(),
              c.card.c_str(), c.driver.c_str(), c.formats.size(), found ? "yes" : "no");
  return c.capture && c.driver == "vivid" && found ? 0 : failed("not listed as a vivid capture device: " + c.error);
}

// Asking for what the device cannot give: each a clear error naming it.
int bad_requests(const std::string& path) {
  auto expect = [&](CaptureRequest r, const char* needle) {
    try {
      V4l2Device d(r);
      d.open();
    } catch (const sh::Error& e) {
      std::printf("error: %s\n", e.what());
      return std::strstr(e.what(), needle) && std::strstr(e.what(), path.c_str());
    }
    std::printf("no error for %s\n", needle);
    return false;
  };
  CaptureRequest mjpeg = request(path);
  mjpeg.pixel_format = fourcc('M', 'J', 'P', 'G');
  CaptureRequest slow = request(path);
  slow.fps = 7;
  const bool all = expect(mjpeg, "does not offer MJPG") &
                   expect(request(path, 2560, 720), "when asked for YUYV 2560x720") & expect(slow, "when asked for 7");
  return all ? 0 : failed("a bad request without its clear error");
}

int buffer_error(const std::string& path) {
  SideBySideSource s(device(path), options());
  for (int i = 0; i < 3; ++i) s.next();
  if (!set_control(path, "Inject V4L2_BUF_FLAG_ERROR", 1)) return failed("no buffer-error control");
  for (int i = 0; i < 5; ++i)
    if (s.next()->stale) return failed("stale after a bad buffer: " + s.status());
  std::printf("buffer error: %u corrupt buffer(s) reported, %u frames after\n", s.counters().corrupt,
              s.counters().frames);
  return s.counters().corrupt >= 1 ? 0 : failed("the bad buffer was not reported");
}

int streamon_error(const std::string& path) {
  if (!set_control(path, "Inject VIDIOC_STREAMON Error", 1)) return failed("no STREAMON-error control");
  try {
    SideBySideSource s(device(path), options());
    return failed("no error at STREAMON");
  } catch (const sh::Error& e) {
    std::printf("streamon error: %s\n", e.what());
    if (!std::strstr(e.what(), "VIDIOC_STREAMON")) return failed("the error does not name STREAMON");
  }
  SideBySideSource again(device(path), options());
  return again.next()->stale ? failed("the next open does not stream") : 0;
}

// A fatal streaming error: DQBUF fails, the camera is reopened and streams again.
int fatal_error(const std::string& path) {
  SideBySideSource s(device(path), options());
  for (int i = 0; i < 3; ++i) s.next();
  if (!set_control(path, "Inject Fatal Streaming Error", 1)) return failed("no fatal-error control");
  for (int i = 0; i < 20 && s.counters().reopens == 0; ++i) s.next();
  for (int i = 0; i < 3; ++i)
    if (s.next()->stale) return failed("stale after the reopen: " + s.status());
  const CaptureCounters& c = s.counters();
  std::printf("fatal error: reported '%s'; lost %u, reopened %u, %u fresh frames\n", s.last_trouble().c_str(), c.lost,
              c.reopens, c.frames);
  const bool named = s.last_trouble().find(path) != std::string::npos;
  return c.lost == 1 && c.reopens == 1 && named ? 0 : failed("not lost and reopened once, with the device named");
}

// vivid's USB-style unplug: the node refuses every call (ENODEV) until its last user
// closes it, then comes back, as a re-plugged camera does: lost, reported, reopened.
int disconnect(const std::string& path) {
  SideBySideSource s(device(path), options());
  for (int i = 0; i < 3; ++i) s.next();
  if (!set_control(path, "Disconnect", 1)) return failed("no disconnect control");
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 20 && s.counters().reopens == 0; ++i) s.next();
  const double back = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int i = 0; i < 3; ++i)
    if (s.next()->stale) return failed("stale after the reopen: " + s.status());
  const CaptureCounters& c = s.counters();
  std::printf("disconnect: reported '%s'; lost %u, reopened %u after %.2f s, %u fresh frames\n",
              s.last_trouble().c_str(), c.lost, c.reopens, back, c.frames);
  const bool named = s.last_trouble().find(path) != std::string::npos;
  return c.lost == 1 && c.reopens == 1 && named ? 0 : failed("not lost and reopened once, with the device named");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  const std::string a = argc > 2 ? argv[2] : "/dev/video0";
  try {
    if (cmd == "stream") return stream(a, argc > 3 ? std::atoi(argv[3]) : 30);
    if (cmd == "side-by-side") return side_by_side(a, argc > 3 ? std::atoi(argv[3]) : 30);
    if (cmd == "paired") return paired(a, argc > 3 ? argv[3] : "/dev/video1", argc > 4 ? std::atoi(argv[4]) : 30);
    if (cmd == "loopback") return loopback(a, argc > 3 ? argv[3] : "/dev/video3", argc > 4 ? std::atoi(argv[4]) : 5);
    if (cmd == "wide") return wide(a, argc > 3 ? std::atoi(argv[3]) : 30);
    if (cmd == "bad-requests") return bad_requests(a);
    if (cmd == "cameras") return cameras(a);
    if (cmd == "buffer-error") return buffer_error(a);
    if (cmd == "streamon-error") return streamon_error(a);
    if (cmd == "fatal-error") return fatal_error(a);
    if (cmd == "disconnect") return disconnect(a);
  } catch (const sh::Error& e) {
    return failed(cmd + ": " + e.what());
  }
  std::fprintf(stderr,
               "usage: vm_v4l2_probe stream|side-by-side|paired|loopback|wide|cameras|bad-requests|buffer-error|"
               "streamon-error|fatal-error|disconnect DEVICE [DEVICE] [FRAMES]\n");
  return 2;
}

// Runs inside the VM (tools/vm/vivid.sh) against the kernel's vivid driver: our V4L2
// capture and the stereo sources over it, one check per command. Prints one line of
// figures per check; exits 0 when the check held, 1 otherwise.
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "core/error.hpp"
#include "platform/stereo_capture.hpp"
#include "platform/v4l2_device.hpp"

namespace {

using namespace sh::platform;
using namespace std::chrono_literals;

constexpr int kWidth = 640, kHeight = 360, kFps = 30;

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

std::unique_ptr<CaptureDevice> device(const std::string& path, int width = kWidth) {
  return std::make_unique<V4l2Device>(request(path, width));
}

CaptureOptions options() {
  CaptureOptions o;
  o.stall_timeout = 2000ms;  // TCG is slow
  o.first_backoff = 100ms;
  o.max_backoff = 400ms;
  return o;
}

// Presses one of vivid's error-injection controls (found by name) through a second
// descriptor of the device.
bool press_control(const std::string& path, const char* name) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) return false;
  v4l2_queryctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  bool pressed = false;
  while (!pressed && ::ioctl(fd, VIDIOC_QUERYCTRL, &q) == 0) {
    if (std::strcmp(reinterpret_cast<const char*>(q.name), name) == 0) {
      v4l2_control c{q.id, 1};
      pressed = ::ioctl(fd, VIDIOC_S_CTRL, &c) == 0;
      if (!pressed) std::printf("setting '%s': %s\n", name, std::strerror(errno));
    }
    q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  ::close(fd);
  if (!pressed) std::printf("no control '%s' on %s\n", name, path.c_str());
  return pressed;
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
  if (!press_control(path, "Inject V4L2_BUF_FLAG_ERROR")) return failed("no buffer-error control");
  for (int i = 0; i < 5; ++i)
    if (s.next()->stale) return failed("stale after a bad buffer: " + s.status());
  std::printf("buffer error: %u corrupt buffer(s) reported, %u frames after\n", s.counters().corrupt,
              s.counters().frames);
  return s.counters().corrupt >= 1 ? 0 : failed("the bad buffer was not reported");
}

int streamon_error(const std::string& path) {
  if (!press_control(path, "Inject VIDIOC_STREAMON Error")) return failed("no STREAMON-error control");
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
  if (!press_control(path, "Inject Fatal Streaming Error")) return failed("no fatal-error control");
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
  if (!press_control(path, "Disconnect")) return failed("no disconnect control");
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
    if (cmd == "bad-requests") return bad_requests(a);
    if (cmd == "cameras") return cameras(a);
    if (cmd == "buffer-error") return buffer_error(a);
    if (cmd == "streamon-error") return streamon_error(a);
    if (cmd == "fatal-error") return fatal_error(a);
    if (cmd == "disconnect") return disconnect(a);
  } catch (const sh::Error& e) {
    return failed(cmd + ": " + e.what());
  }
  std::fprintf(
      stderr,
      "usage: vm_v4l2_probe stream|side-by-side|paired|cameras|bad-requests|buffer-error|streamon-error|fatal-error|"
      "disconnect DEVICE [DEVICE] [FRAMES]\n");
  return 2;
}

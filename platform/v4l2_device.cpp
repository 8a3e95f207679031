#include "platform/v4l2_device.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "core/error.hpp"

namespace sh::platform {
namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do r = ::ioctl(fd, request, arg);
  while (r < 0 && errno == EINTR);
  return r;
}

std::string errno_text() {
  return std::strerror(errno);
}

std::string size_text(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

std::string fps_text(double fps) {
  char s[32];
  std::snprintf(s, sizeof s, "%.4g", fps);
  return s;
}

std::int64_t monotonic_now_ns() {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return std::int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec;
}

v4l2_buffer mmap_buffer(std::uint32_t index) {
  v4l2_buffer b{};
  b.index = index;
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  return b;
}

std::vector<v4l2_fmtdesc> pixel_formats(int fd) {
  std::vector<v4l2_fmtdesc> out;
  v4l2_fmtdesc d{};
  d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  for (; xioctl(fd, VIDIOC_ENUM_FMT, &d) == 0; ++d.index) out.push_back(d);
  return out;
}

std::string frame_rates(int fd, std::uint32_t format, std::uint32_t w, std::uint32_t h) {
  std::string out;
  v4l2_frmivalenum f{};
  f.pixel_format = format;
  f.width = w;
  f.height = h;
  for (; xioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &f) == 0 && f.type == V4L2_FRMIVAL_TYPE_DISCRETE; ++f.index) {
    const v4l2_fract t = f.discrete;
    if (t.numerator > 0) out += (out.empty() ? "" : ", ") + fps_text(double(t.denominator) / t.numerator);
  }
  return out.empty() ? "" : " @ " + out + " fps";
}

std::vector<std::string> frame_sizes(int fd, std::uint32_t format) {
  std::vector<std::string> out;
  v4l2_frmsizeenum s{};
  s.pixel_format = format;
  for (; xioctl(fd, VIDIOC_ENUM_FRAMESIZES, &s) == 0; ++s.index) {
    if (s.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
      out.push_back(size_text(s.discrete.width, s.discrete.height) +
                    frame_rates(fd, format, s.discrete.width, s.discrete.height));
    } else {
      const v4l2_frmsize_stepwise& r = s.stepwise;
      out.push_back(size_text(r.min_width, r.min_height) + ".." + size_text(r.max_width, r.max_height));
      break;
    }
  }
  return out;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : "; ") + s;
  return out.empty() ? "none listed" : out;
}

}  // namespace

std::string fourcc_name(std::uint32_t code) {
  constexpr std::uint32_t kBigEndian = 1u << 31;  // V4L2_PIX_FMT_FLAG_BE
  std::string s;
  for (int i = 0; i < 4; ++i) s += static_cast<char>((code & ~kBigEndian) >> (8 * i) & 0xff);
  while (s.back() == ' ') s.pop_back();
  return code & kBigEndian ? s + "-BE" : s;
}

std::string describe(const CaptureFormat& f) {
  return f.card + " (" + f.driver + "): " + fourcc_name(f.pixel_format) + " " + size_text(f.width, f.height) +
         (f.fps > 0 ? " at " + fps_text(f.fps) + " fps" : " at the driver's frame rate");
}

V4l2Device::V4l2Device(CaptureRequest request) : request_(std::move(request)) {}

V4l2Device::~V4l2Device() {
  V4l2Device::close();
}

void V4l2Device::open() {
  close();
  fd_ = ::open(request_.path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw Error(request_.path + ": cannot open: " + errno_text());
  try {
    check_capture_device();
    negotiate_format();
    negotiate_frame_rate();
    map_buffers();
    start_streaming();
  } catch (...) {
    close();
    throw;
  }
}

void V4l2Device::check_capture_device() {
  const std::string& path = request_.path;
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISCHR(st.st_mode))
    throw Error(path + " is not a V4L2 capture device (not a character device)");
  v4l2_capability cap{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) != 0)
    throw Error(path + " is not a V4L2 device (VIDIOC_QUERYCAP: " + errno_text() + ")");
  format_.driver = reinterpret_cast<const char*>(cap.driver);
  format_.card = reinterpret_cast<const char*>(cap.card);
  const std::uint32_t caps = cap.capabilities & V4L2_CAP_DEVICE_CAPS ? cap.device_caps : cap.capabilities;
  const std::string which = path + " (" + format_.card + ", driver " + format_.driver + ")";
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) {
    if (caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE)
      throw Error(which + " is a multi-planar capture device: not supported yet");
    throw Error(which + " is not a video capture device");
  }
  if (!(caps & V4L2_CAP_STREAMING)) throw Error(which + " has no streaming I/O");
}

void V4l2Device::negotiate_format() {
  const std::string& path = request_.path;
  const std::string asked = fourcc_name(request_.pixel_format);
  std::vector<std::string> offered;
  for (const v4l2_fmtdesc& d : pixel_formats(fd_)) offered.push_back(fourcc_name(d.pixelformat));
  if (std::find(offered.begin(), offered.end(), asked) == offered.end())
    throw Error(path + " does not offer " + asked + "; it offers " + joined(offered));
  v4l2_format f{};
  f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  f.fmt.pix.width = static_cast<std::uint32_t>(request_.width);
  f.fmt.pix.height = static_cast<std::uint32_t>(request_.height);
  f.fmt.pix.pixelformat = request_.pixel_format;
  f.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd_, VIDIOC_S_FMT, &f) != 0) throw Error(path + ": VIDIOC_S_FMT: " + errno_text());
  const v4l2_pix_format& p = f.fmt.pix;
  if (p.pixelformat != request_.pixel_format || int(p.width) != request_.width || int(p.height) != request_.height)
    throw Error(path + " gives " + fourcc_name(p.pixelformat) + " " + size_text(p.width, p.height) +
                " when asked for " + asked + " " + size_text(request_.width, request_.height) + "; " + asked +
                " sizes it offers: " + joined(frame_sizes(fd_, request_.pixel_format)));
  if (p.field != V4L2_FIELD_NONE && p.field != V4L2_FIELD_ANY)
    throw Error(path + " gives interlaced frames (field order " + std::to_string(p.field) + "): not supported");
  const bool compressed = p.pixelformat == kMjpeg;
  if (!compressed && (p.bytesperline < p.width * 2 || p.sizeimage < p.bytesperline * p.height))
    throw Error(path + ": the driver's row stride " + std::to_string(p.bytesperline) + " and image size " +
                std::to_string(p.sizeimage) + " do not hold " + size_text(p.width, p.height) + " " + asked);
  format_.pixel_format = p.pixelformat;
  format_.width = int(p.width);
  format_.height = int(p.height);
  format_.stride = compressed ? 0 : int(p.bytesperline);
}

void V4l2Device::negotiate_frame_rate() {
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_G_PARM, &parm) != 0 || !(parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
    format_.fps = 0;  // a driver without frame-rate control runs at its own
    return;
  }
  parm.parm.capture.timeperframe = {1000, static_cast<std::uint32_t>(std::lround(request_.fps * 1000))};
  if (xioctl(fd_, VIDIOC_S_PARM, &parm) != 0) throw Error(request_.path + ": VIDIOC_S_PARM: " + errno_text());
  const v4l2_fract t = parm.parm.capture.timeperframe;
  format_.fps = t.numerator ? double(t.denominator) / t.numerator : 0;
  if (std::abs(format_.fps - request_.fps) > 0.01 * request_.fps)
    throw Error(request_.path + " gives " + fps_text(format_.fps) + " fps at " +
                size_text(format_.width, format_.height) + " when asked for " + fps_text(request_.fps) +
                "; it offers " + joined(frame_sizes(fd_, format_.pixel_format)));
}

void V4l2Device::map_buffers() {
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(request_.buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &req) != 0) throw Error(request_.path + ": VIDIOC_REQBUFS: " + errno_text());
  if (req.count < 2)
    throw Error(request_.path + ": the driver gave " + std::to_string(req.count) + " buffer(s), 2 needed");
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b = mmap_buffer(i);
    if (xioctl(fd_, VIDIOC_QUERYBUF, &b) != 0) throw Error(request_.path + ": VIDIOC_QUERYBUF: " + errno_text());
    void* p = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
    if (p == MAP_FAILED) throw Error(request_.path + ": mmap of buffer " + std::to_string(i) + ": " + errno_text());
    mappings_.push_back({p, b.length});
  }
}

void V4l2Device::start_streaming() {
  for (std::size_t i = 0; i < mappings_.size(); ++i) {
    v4l2_buffer b = mmap_buffer(static_cast<std::uint32_t>(i));
    if (xioctl(fd_, VIDIOC_QBUF, &b) != 0) throw Error(request_.path + ": VIDIOC_QBUF: " + errno_text());
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMON, &type) != 0) throw Error(request_.path + ": VIDIOC_STREAMON: " + errno_text());
}

void V4l2Device::close() {
  if (fd_ < 0) return;
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  xioctl(fd_, VIDIOC_STREAMOFF, &type);  // fails on a device that is gone: nothing to stop
  for (const Mapping& m : mappings_) ::munmap(m.start, m.length);
  mappings_.clear();
  ::close(fd_);
  fd_ = -1;
}

std::size_t V4l2Device::mapped_bytes() const {
  std::size_t sum = 0;
  for (const Mapping& m : mappings_) sum += m.length;
  return sum;
}

Dequeued V4l2Device::lose(const char* what) {
  last_error_ = request_.path + ": " + what + ": " + errno_text();
  return Dequeued::lost;
}

Dequeued V4l2Device::dequeue(std::chrono::milliseconds timeout, CapturedBuffer& out) {
  pollfd p{fd_, POLLIN, 0};
  int r;
  do r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  while (r < 0 && errno == EINTR);
  if (r < 0) return lose("poll");
  if (r == 0) return Dequeued::timeout;
  v4l2_buffer b = mmap_buffer(0);
  if (xioctl(fd_, VIDIOC_DQBUF, &b) != 0) {
    if (errno != EAGAIN) return lose("VIDIOC_DQBUF");
    if (!(p.revents & (POLLERR | POLLHUP | POLLNVAL))) return Dequeued::timeout;
    errno = EIO;
    return lose("poll gave an error and no buffer");
  }
  out = {static_cast<const std::uint8_t*>(mappings_[b.index].start), b.bytesused, 0, b.sequence, int(b.index)};
  const std::size_t expected = std::max<std::size_t>(1, std::size_t(format_.stride) * format_.height);
  if (b.flags & V4L2_BUF_FLAG_ERROR || b.bytesused < expected) {
    last_error_ = request_.path + ": buffer " + std::to_string(b.sequence) +
                  (b.flags & V4L2_BUF_FLAG_ERROR ? " flagged as bad by the driver" : " came back short");
    requeue(out);
    return Dequeued::corrupt;
  }
  // A driver that stamps buffers with another clock is paired by when they arrived.
  const bool monotonic = (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  out.timestamp_ns =
      monotonic ? std::int64_t{b.timestamp.tv_sec} * 1'000'000'000 + b.timestamp.tv_usec * 1000 : monotonic_now_ns();
  return Dequeued::frame;
}

void V4l2Device::requeue(const CapturedBuffer& buffer) {
  v4l2_buffer b = mmap_buffer(static_cast<std::uint32_t>(buffer.index));
  xioctl(fd_, VIDIOC_QBUF, &b);  // a device that is gone says so at the next dequeue
}

CameraInfo query_camera(const std::string& path) {
  CameraInfo info;
  info.path = path;
  const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    info.error = "cannot open: " + errno_text();
    return info;
  }
  v4l2_capability cap{};
  if (xioctl(fd, VIDIOC_QUERYCAP, &cap) != 0) {
    info.error = "not a V4L2 device: " + errno_text();
  } else {
    info.driver = reinterpret_cast<const char*>(cap.driver);
    info.card = reinterpret_cast<const char*>(cap.card);
    const std::uint32_t caps = cap.capabilities & V4L2_CAP_DEVICE_CAPS ? cap.device_caps : cap.capabilities;
    info.capture = (caps & V4L2_CAP_VIDEO_CAPTURE) && (caps & V4L2_CAP_STREAMING);
    for (const v4l2_fmtdesc& d : info.capture ? pixel_formats(fd) : std::vector<v4l2_fmtdesc>{})
      info.formats.push_back(
          {fourcc_name(d.pixelformat), reinterpret_cast<const char*>(d.description), frame_sizes(fd, d.pixelformat)});
  }
  ::close(fd);
  return info;
}

std::vector<std::string> video_device_paths(const std::string& dir) {
  std::vector<std::pair<int, std::string>> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 5 && name.starts_with("video") &&
        std::all_of(name.begin() + 5, name.end(), [](char c) { return c >= '0' && c <= '9'; }))
      found.emplace_back(std::stoi(name.substr(5)), entry.path().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& f : found) out.push_back(std::move(f.second));
  return out;
}

}  // namespace sh::platform

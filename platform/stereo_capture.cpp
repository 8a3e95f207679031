#include "platform/stereo_capture.hpp"

#include <algorithm>
#include <thread>

#include "core/error.hpp"
#include "platform/v4l2_device.hpp"
#include "simd/colour.hpp"

namespace sh::platform {
namespace {

using Clock = KeptCamera::Clock;

std::string seconds_text(std::chrono::milliseconds t) {
  char s[32];
  std::snprintf(s, sizeof s, "%.2g s", t.count() / 1000.0);
  return s;
}

// Pixels [x0, x0 + out.width) of every row of a YUYV buffer, as RGB.
void convert_yuyv(const CapturedBuffer& buffer, const CaptureFormat& format, int x0, ImageU8& out) {
  for (int y = 0; y < out.height; ++y)
    simd::yuyv_to_rgb_neon(buffer.data + std::ptrdiff_t(y) * format.stride + 2 * x0, out.width, out.row(y));
}

}  // namespace

KeptCamera::KeptCamera(std::unique_ptr<CaptureDevice> device, const CaptureOptions& options, CaptureCounters& counters,
                       std::string& trouble)
    : device_(std::move(device)),
      options_(options),
      counters_(counters),
      trouble_(trouble),
      backoff_(options.first_backoff) {
  device_->open();
  format_ = device_->format();
  last_good_ = Clock::now();
}

Clock::time_point KeptCamera::wake_by(Clock::time_point deadline, Clock::time_point now) const {
  return options_.stop ? std::min(deadline, now + options_.stop_poll) : deadline;
}

bool KeptCamera::next(Clock::time_point deadline, CapturedBuffer& out) {
  for (;;) {
    const auto now = Clock::now();
    if (options_.stop && *options_.stop) return false;
    if (!device_->is_open() && now >= retry_at_) try_reopen(now);
    if (!device_->is_open()) {
      if (now >= deadline) return false;
      std::this_thread::sleep_until(std::min(wake_by(deadline, now), retry_at_));
      continue;
    }
    const auto left =
        std::chrono::ceil<std::chrono::milliseconds>(std::max(wake_by(deadline, now) - now, Clock::duration{0}));
    switch (device_->dequeue(left, out)) {
      case Dequeued::frame:
        note_sequence(out.sequence);
        last_good_ = Clock::now();
        if (!status_.empty()) status_.clear();
        return true;
      case Dequeued::timeout: break;
      case Dequeued::corrupt:
        note_sequence(out.sequence);  // counted as corrupt, not also as a gap
        ++counters_.corrupt;
        status_ = trouble_ = device_->last_error();
        break;  // a stream of bad buffers must not hold the loop: the deadline below
      case Dequeued::lost: lose(now, device_->last_error()); continue;
    }
    const auto after = Clock::now();
    if (silent_too_long(after))
      lose(after, device_->name() + " gave no good frame in " + seconds_text(options_.silence_timeout));
    else if (after >= deadline)
      return false;
  }
}

void KeptCamera::note_sequence(std::uint32_t sequence) {
  if (have_sequence_ && sequence > last_sequence_ + 1) counters_.dropped_camera += sequence - last_sequence_ - 1;
  have_sequence_ = true;
  last_sequence_ = sequence;
}

void KeptCamera::lose(Clock::time_point now, const std::string& why) {
  ++counters_.lost;
  status_ = trouble_ = "camera lost: " + why + "; reopening in " + seconds_text(backoff_);
  device_->close();
  have_sequence_ = false;
  retry_at_ = now + backoff_;
}

void KeptCamera::try_reopen(Clock::time_point now) {
  try {
    device_->open();
    const CaptureFormat& f = device_->format();
    if (f.pixel_format != format_.pixel_format || f.width != format_.width || f.height != format_.height) {
      device_->close();
      throw Error(device_->name() + " came back as " + describe(f) + ", not " + describe(format_));
    }
    format_ = f;  // the stride may differ
    last_good_ = now;
    ++counters_.reopens;
    backoff_ = options_.first_backoff;
    status_ = "camera " + device_->name() + " reopened";
  } catch (const Error& e) {
    status_ = trouble_ = std::string("camera lost: ") + e.what() + "; next try in " + seconds_text(backoff_);
    retry_at_ = now + backoff_;
    backoff_ = std::min(backoff_ * 2, options_.max_backoff);
  }
}

CaptureSource::CaptureSource(const CaptureOptions& options)
    : options_(options), no_fresh_frame_("no fresh frame in " + seconds_text(options.stall_timeout)) {}

SourceHealth CaptureSource::health() const {
  const CaptureCounters& c = counters_;
  SourceHealth h{{c.dropped_camera, c.dropped_pairing}, CameraState::streaming, c.lost, c.reopens, {}};
  if (c.lost != c.reopens)
    h.camera = CameraState::lost;
  else if (frame_.stale)
    h.camera = CameraState::stalled;
  if (h.camera != CameraState::streaming) h.trouble = status().empty() ? no_fresh_frame_ : status();
  return h;
}

void CaptureSource::size_frame(int view_width, int height) {
  frame_.left = ImageU8(view_width, height, 3);
  frame_.right = ImageU8(view_width, height, 3);
  frame_.index = -1;
}

const StereoFrame* CaptureSource::fresh(std::int64_t timestamp_ns) {
  ++frame_.index;
  frame_.timestamp_ns = timestamp_ns;
  frame_.stale = false;
  ++counters_.frames;
  if (correction_) correction_->apply(frame_);
  return &frame_;
}

void CaptureSource::prepare_conversion(const CaptureFormat& f) {
  if (f.pixel_format == kMjpeg && !mjpeg_) mjpeg_ = std::make_unique<MjpegDecoder>();
  if (f.pixel_format != kYuyv && f.pixel_format != kMjpeg)
    throw Error(f.card + ": " + fourcc_name(f.pixel_format) + " frames are not converted; YUYV and MJPG are");
}

bool CaptureSource::decode(const CapturedBuffer& buffer, const CaptureFormat& format, ImageU8& out) {
  if (format.pixel_format == kYuyv) {
    convert_yuyv(buffer, format, 0, out);
    return true;
  }
  if (mjpeg_->decode(buffer.data, buffer.bytes, out)) return true;
  ++counters_.corrupt;
  trouble_ = "frame " + std::to_string(buffer.sequence) + ": " + mjpeg_->error();
  return false;
}

const StereoFrame* CaptureSource::stale() {
  if (stopped()) return nullptr;
  frame_.stale = true;
  ++counters_.stale;
  return &frame_;
}

SideBySideSource::SideBySideSource(std::unique_ptr<CaptureDevice> device, const CaptureOptions& options)
    : CaptureSource(options), camera_(std::move(device), options, counters_, trouble_) {
  const CaptureFormat& f = camera_.format();
  prepare_conversion(f);
  if (f.width % 4 != 0)
    throw Error("a side-by-side frame " + std::to_string(f.width) + " pixels wide does not split into two halves");
  size_frame(f.width / 2, f.height);
  if (f.pixel_format == kMjpeg) whole_ = ImageU8(f.width, f.height, 3);
}

const StereoFrame* SideBySideSource::next() {
  const auto deadline = Clock::now() + options_.stall_timeout;
  for (;;) {
    CapturedBuffer b;
    if (!camera_.next(deadline, b)) return stale();
    const bool converted = split(b);
    camera_.release(b);
    if (converted) return fresh(b.timestamp_ns);
    if (Clock::now() >= deadline) return stale();
  }
}

bool SideBySideSource::split(const CapturedBuffer& b) {
  const CaptureFormat& f = camera_.format();
  if (f.pixel_format == kYuyv) {
    convert_yuyv(b, f, 0, frame_.left);
    convert_yuyv(b, f, frame_.left.width, frame_.right);
    return true;
  }
  if (!decode(b, f, whole_)) return false;
  const std::size_t half = std::size_t(frame_.left.stride());
  for (int y = 0; y < f.height; ++y) {
    std::copy_n(whole_.row(y), half, frame_.left.row(y));
    std::copy_n(whole_.row(y) + half, half, frame_.right.row(y));
  }
  return true;
}

std::string SideBySideSource::describe_format() const {
  return describe(camera_.format()) + ", split into two " + std::to_string(width()) + "x" + std::to_string(height()) +
         " views";
}

PairedSource::PairedSource(std::unique_ptr<CaptureDevice> left, std::unique_ptr<CaptureDevice> right,
                           const CaptureOptions& options)
    : CaptureSource(options),
      left_(std::move(left), options, counters_, trouble_),
      right_(std::move(right), options, counters_, trouble_) {
  const CaptureFormat &l = left_.format(), &r = right_.format();
  prepare_conversion(l);
  prepare_conversion(r);
  if (l.width != r.width || l.height != r.height)
    throw Error("the two cameras differ in size: " + describe(l) + " and " + describe(r));
  const double fps = l.fps > 0 ? l.fps : options.fallback_fps;
  tolerance_ns_ = static_cast<std::int64_t>(options.pairing_tolerance * 1e9 / fps);
  size_frame(l.width, l.height);
}

// The older of two unpaired buffers can only meet newer ones from the other camera,
// all farther away: it is dropped.
bool PairedSource::take_pair(Clock::time_point deadline) {
  for (;;) {
    if (!holding_left_ && !(holding_left_ = left_.next(deadline, left_buffer_))) return false;
    if (!holding_right_ && !(holding_right_ = right_.next(deadline, right_buffer_))) return false;
    const std::int64_t gap = left_buffer_.timestamp_ns - right_buffer_.timestamp_ns;
    if (gap <= tolerance_ns_ && gap >= -tolerance_ns_) {
      last_gap_ns_ = gap;
      return true;
    }
    ++counters_.dropped_pairing;
    if (gap < 0) {
      left_.release(left_buffer_);
      holding_left_ = false;
    } else {
      right_.release(right_buffer_);
      holding_right_ = false;
    }
  }
}

const StereoFrame* PairedSource::next() {
  const auto deadline = Clock::now() + options_.stall_timeout;
  for (;;) {
    if (!take_pair(deadline)) return stale();
    const bool converted =
        decode(left_buffer_, left_.format(), frame_.left) && decode(right_buffer_, right_.format(), frame_.right);
    left_.release(left_buffer_);
    right_.release(right_buffer_);
    holding_left_ = holding_right_ = false;
    if (converted) return fresh(left_buffer_.timestamp_ns);
    if (Clock::now() >= deadline) return stale();
  }
}

const std::string& PairedSource::status() const {
  return left_.status().empty() ? right_.status() : left_.status();
}

std::string PairedSource::describe_format() const {
  return "left " + describe(left_.format()) + ", right " + describe(right_.format()) + ", paired within " +
         std::to_string(tolerance_ns_ / 1000) + " us";
}

std::unique_ptr<CaptureSource> open_v4l2_source(std::string_view devices, std::uint32_t pixel_format, int width,
                                                int height, double fps, const CaptureOptions& options) {
  const auto comma = devices.find(',');
  auto device = [&](std::string_view path) {
    if (path.empty()) throw Error("v4l2:" + std::string(devices) + ": a device path is empty");
    CaptureRequest request;
    request.path = path;
    request.pixel_format = pixel_format;
    request.width = width;
    request.height = height;
    request.fps = fps;
    return std::make_unique<V4l2Device>(request);
  };
  if (comma == std::string_view::npos) return std::make_unique<SideBySideSource>(device(devices), options);
  return std::make_unique<PairedSource>(device(devices.substr(0, comma)), device(devices.substr(comma + 1)), options);
}

}  // namespace sh::platform

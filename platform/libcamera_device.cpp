#include "platform/libcamera_device.hpp"

#include <sys/mman.h>
#include <time.h>

#include <libcamera/libcamera.h>
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <condition_variable>
#include <cstring>
#include <mutex>

#include "core/error.hpp"

// Only API common to Debian 12's libcamera 0.0.3 and the boards' newer ones is used
// (compiled against 0.0.3, 0.4 and 0.7 headers): a braced list of stream roles (0.0.3
// takes a vector, 0.1+ a Span or an initializer_list), no transform or orientation.
static_assert(LIBCAMERA_VERSION_MAJOR > 0 || LIBCAMERA_VERSION_MINOR > 0 || LIBCAMERA_VERSION_PATCH >= 3,
              "libcamera 0.0.3 or newer is needed");

namespace sh::platform {

namespace lc = libcamera;

class LibcameraManager {
 public:
  LibcameraManager() {
    if (const int r = manager.start(); r < 0) throw Error(std::string("libcamera cannot start: ") + std::strerror(-r));
  }
  LibcameraManager(const LibcameraManager&) = delete;
  LibcameraManager& operator=(const LibcameraManager&) = delete;

  lc::CameraManager manager;  // its destructor stops it
};

namespace {

std::string size_text(const lc::Size& s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

std::string format_text(const lc::PixelFormat& f, const lc::Size& s) {
  return fourcc_name(f.fourcc()) + " " + size_text(s);
}

// One camera manager per process, shared while anything holds it.
std::shared_ptr<LibcameraManager> shared_manager() {
  static std::mutex mutex;
  static std::weak_ptr<LibcameraManager> held;
  std::lock_guard lock(mutex);
  std::shared_ptr<LibcameraManager> m = held.lock();
  if (!m) held = m = std::make_shared<LibcameraManager>();
  return m;
}

std::string offered_formats(const lc::StreamFormats& formats) {
  std::string out;
  for (const lc::PixelFormat& f : formats.pixelformats()) {
    const lc::SizeRange r = formats.range(f);
    out += (out.empty() ? "" : "; ") + fourcc_name(f.fourcc()) + " " + size_text(r.min) + ".." + size_text(r.max);
  }
  return out.empty() ? "none listed" : out;
}

std::string camera_list(const lc::CameraManager& manager) {
  std::string out;
  int i = 0;
  for (const auto& c : manager.cameras()) out += (out.empty() ? "" : ", ") + std::to_string(i++) + ": " + c->id();
  return out;
}

// "0" is libcamera's first camera; anything not all digits is a camera id.
std::string resolve_camera(const lc::CameraManager& manager, std::string_view name, std::string_view spec) {
  const auto cameras = manager.cameras();
  if (cameras.empty())
    throw Error("libcamera:" + std::string(spec) + ": no camera found (libcamera " + lc::CameraManager::version() +
                " lists none; is the sensor connected and enabled?)");
  if (name.empty()) throw Error("libcamera:" + std::string(spec) + ": a camera is empty");
  std::size_t index = 0;
  const auto [end, ec] = std::from_chars(name.data(), name.data() + name.size(), index);
  if (ec == std::errc() && end == name.data() + name.size() && index < cameras.size()) return cameras[index]->id();
  for (const auto& c : cameras)
    if (c->id() == name) return c->id();
  throw Error("libcamera:" + std::string(spec) + ": no camera " + std::string(name) + "; found " +
              camera_list(manager));
}

// CLOCK_BOOTTIME (libcamera's sensor timestamps) ahead of CLOCK_MONOTONIC (the V4L2
// source's and the link's): the time the board spent suspended.
std::int64_t boottime_ahead_ns() {
  timespec boot{}, mono{};
  ::clock_gettime(CLOCK_BOOTTIME, &boot);
  ::clock_gettime(CLOCK_MONOTONIC, &mono);
  return (std::int64_t{boot.tv_sec} - mono.tv_sec) * 1'000'000'000 + (boot.tv_nsec - mono.tv_nsec);
}

}  // namespace

// The open camera: its configuration, mapped buffers, one request per buffer, and the
// requests libcamera has completed and we have not taken yet (filled on its thread).
struct LibcameraDevice::State {
  struct Mapping {
    void* start = MAP_FAILED;
    std::size_t length = 0;
    const std::uint8_t* data = nullptr;
  };

  std::shared_ptr<lc::Camera> camera;
  bool acquired = false, started = false;
  std::unique_ptr<lc::CameraConfiguration> config;
  lc::Stream* stream = nullptr;
  std::unique_ptr<lc::FrameBufferAllocator> allocator;
  std::vector<Mapping> mappings;
  std::vector<std::unique_ptr<lc::Request>> requests;

  std::mutex mutex;
  std::condition_variable ready;
  std::vector<lc::Request*> completed;  // a ring of requests.size()
  std::size_t head = 0, count = 0;
  bool disconnected = false;

  void on_completed(lc::Request* request) {
    if (request->status() == lc::Request::RequestCancelled) return;  // stopping
    {
      std::lock_guard lock(mutex);
      completed[(head + count++) % completed.size()] = request;
    }
    ready.notify_one();
  }
  void on_disconnected() {
    {
      std::lock_guard lock(mutex);
      disconnected = true;
    }
    ready.notify_one();
  }
};

LibcameraDevice::LibcameraDevice(std::shared_ptr<LibcameraManager> manager, CaptureRequest request)
    : manager_(std::move(manager)), request_(std::move(request)) {}

LibcameraDevice::~LibcameraDevice() {
  LibcameraDevice::close();
}

bool LibcameraDevice::is_open() const {
  return state_ != nullptr;
}

namespace {

void configure(const std::string& id, lc::Camera& camera, const CaptureRequest& request,
               std::unique_ptr<lc::CameraConfiguration>& config) {
  config = camera.generateConfiguration({lc::StreamRole::VideoRecording});
  if (!config || config->empty()) throw Error("libcamera camera " + id + " has no video stream");
  lc::StreamConfiguration& s = config->at(0);
  const lc::PixelFormat asked(request.pixel_format);
  const lc::Size asked_size(unsigned(request.width), unsigned(request.height));
  s.pixelFormat = asked;
  s.size = asked_size;
  s.bufferCount = unsigned(request.buffers);
  const std::string offers = "; it offers " + offered_formats(s.formats());
  if (config->validate() == lc::CameraConfiguration::Invalid)
    throw Error("libcamera camera " + id + " cannot be configured for " + format_text(asked, asked_size) + offers);
  if (s.pixelFormat != asked || s.size != asked_size)
    throw Error("libcamera camera " + id + " gives " + format_text(s.pixelFormat, s.size) + " when asked for " +
                format_text(asked, asked_size) + offers);
  if (s.pixelFormat != lc::PixelFormat(kMjpeg) && s.stride < s.size.width * 2)
    throw Error("libcamera camera " + id + ": its row stride " + std::to_string(s.stride) + " does not hold " +
                format_text(s.pixelFormat, s.size));
  if (const int r = camera.configure(config.get()); r < 0)
    throw Error("libcamera camera " + id + ": configure: " + std::strerror(-r));
}

// properties::Model is a std::string in 0.0.3 and 0.4, a std::string_view in 0.7.
std::string camera_model(const lc::Camera& camera, const std::string& fallback) {
  const auto model = camera.properties().get(lc::properties::Model);
  return model ? std::string(*model) : fallback;
}

}  // namespace

void LibcameraDevice::open() {
  close();
  const std::string& id = request_.path;
  state_ = std::make_unique<State>();
  State& s = *state_;
  try {
    s.camera = manager_->manager.get(id);
    if (!s.camera) throw Error("libcamera camera " + id + " is not present (unplugged?)");
    if (const int r = s.camera->acquire(); r < 0)
      throw Error("libcamera camera " + id + " cannot be acquired (in use?): " + std::strerror(-r));
    s.acquired = true;
    configure(id, *s.camera, request_, s.config);
    s.stream = s.config->at(0).stream();
    map_buffers();
    start();
  } catch (...) {
    close();
    throw;
  }
}

void LibcameraDevice::map_buffers() {
  State& s = *state_;
  const std::string& id = request_.path;
  s.allocator = std::make_unique<lc::FrameBufferAllocator>(s.camera);
  if (const int r = s.allocator->allocate(s.stream); r < 2)
    throw Error("libcamera camera " + id + ": " +
                (r < 0 ? std::string("buffer allocation: ") + std::strerror(-r) : "fewer than 2 buffers"));
  for (const auto& buffer : s.allocator->buffers(s.stream)) {
    const lc::FrameBuffer::Plane& plane = buffer->planes().front();
    State::Mapping m;
    m.length = plane.offset + plane.length;
    m.start = ::mmap(nullptr, m.length, PROT_READ, MAP_SHARED, plane.fd.get(), 0);
    if (m.start == MAP_FAILED) throw Error("libcamera camera " + id + ": mmap: " + std::strerror(errno));
    m.data = static_cast<const std::uint8_t*>(m.start) + plane.offset;
    s.mappings.push_back(m);
    s.requests.push_back(s.camera->createRequest(s.requests.size()));
    if (!s.requests.back() || s.requests.back()->addBuffer(s.stream, buffer.get()) < 0)
      throw Error("libcamera camera " + id + ": cannot make a request for its buffer");
  }
  s.completed.assign(s.requests.size(), nullptr);
}

void LibcameraDevice::start() {
  State& s = *state_;
  const std::string& id = request_.path;
  s.camera->requestCompleted.connect(&s, &State::on_completed);
  s.camera->disconnected.connect(&s, &State::on_disconnected);
  lc::ControlList controls(lc::controls::controls);
  const bool rate_control = s.camera->controls().count(&lc::controls::FrameDurationLimits) > 0;
  if (rate_control) {
    const std::int64_t period_us = std::llround(1e6 / request_.fps);
    controls.set(lc::controls::FrameDurationLimits, lc::Span<const std::int64_t, 2>({period_us, period_us}));
  }
  if (const int r = s.camera->start(&controls); r < 0)
    throw Error("libcamera camera " + id + ": start: " + std::strerror(-r));
  s.started = true;
  for (auto& request : s.requests)
    if (const int r = s.camera->queueRequest(request.get()); r < 0)
      throw Error("libcamera camera " + id + ": queueRequest: " + std::strerror(-r));
  const lc::StreamConfiguration& c = s.config->at(0);
  format_ = {c.pixelFormat.fourcc(),
             int(c.size.width),
             int(c.size.height),
             c.pixelFormat == lc::PixelFormat(kMjpeg) ? 0 : int(c.stride),
             rate_control ? request_.fps : 0,
             "libcamera " + lc::CameraManager::version(),
             camera_model(*s.camera, id)};
}

void LibcameraDevice::close() {
  if (!state_) return;
  State& s = *state_;
  if (s.started) s.camera->stop();
  if (s.camera) {
    s.camera->requestCompleted.disconnect(&s);
    s.camera->disconnected.disconnect(&s);
  }
  s.requests.clear();
  for (const State::Mapping& m : s.mappings) ::munmap(m.start, m.length);
  if (s.allocator) s.allocator->free(s.stream);
  s.allocator.reset();
  s.config.reset();
  if (s.acquired) s.camera->release();
  state_.reset();
}

Dequeued LibcameraDevice::dequeue(std::chrono::milliseconds timeout, CapturedBuffer& out) {
  State& s = *state_;
  lc::Request* request = nullptr;
  {
    std::unique_lock lock(s.mutex);
    if (!s.ready.wait_for(lock, timeout, [&] { return s.count > 0 || s.disconnected; })) return Dequeued::timeout;
    if (s.disconnected) {
      last_error_ = "libcamera camera " + request_.path + " disconnected";
      return Dequeued::lost;
    }
    request = s.completed[s.head];
    s.head = (s.head + 1) % s.completed.size();
    --s.count;
  }
  const lc::FrameBuffer* buffer = request->findBuffer(s.stream);
  const lc::FrameMetadata& m = buffer->metadata();
  const auto index = static_cast<std::size_t>(request->cookie());
  const std::size_t bytes = m.planes().empty() ? 0 : m.planes()[0].bytesused;
  const auto sensor_ns = request->metadata().get(lc::controls::SensorTimestamp);
  const std::int64_t monotonic_ns = sensor_ns ? *sensor_ns - boottime_ahead_ns() : std::int64_t(m.timestamp);
  out = {s.mappings[index].data, bytes, monotonic_ns, m.sequence, int(index)};
  const std::size_t expected = std::max<std::size_t>(1, std::size_t(format_.stride) * format_.height);
  if (m.status != lc::FrameMetadata::FrameSuccess || bytes < expected) {
    last_error_ = "libcamera camera " + request_.path + ": frame " + std::to_string(m.sequence) +
                  (m.status != lc::FrameMetadata::FrameSuccess ? " came back with an error" : " came back short");
    requeue(out);
    return Dequeued::corrupt;
  }
  return Dequeued::frame;
}

std::size_t LibcameraDevice::mapped_bytes() const {
  std::size_t sum = 0;
  if (state_)
    for (const State::Mapping& m : state_->mappings) sum += m.length;
  return sum;
}

void LibcameraDevice::requeue(const CapturedBuffer& buffer) {
  State& s = *state_;
  lc::Request* request = s.requests[std::size_t(buffer.index)].get();
  request->reuse(lc::Request::ReuseBuffers);
  s.camera->queueRequest(request);  // a camera that is gone says so at the next dequeue
}

LibcameraList list_libcameras() {
  LibcameraList list;
  list.version = lc::CameraManager::version();
  try {
    const auto manager = shared_manager();
    for (const auto& camera : manager->manager.cameras()) {
      LibcameraInfo info{camera->id(), camera_model(*camera, "?"), {}};
      const auto config = camera->generateConfiguration({lc::StreamRole::VideoRecording});
      if (config && !config->empty()) info.formats.push_back(offered_formats(config->at(0).formats()));
      list.cameras.push_back(std::move(info));
    }
  } catch (const Error& e) {
    list.error = e.what();
  }
  return list;
}

std::unique_ptr<CaptureSource> open_libcamera_source(std::string_view cameras, std::uint32_t pixel_format, int width,
                                                     int height, double fps, const CaptureOptions& options) {
  const auto manager = shared_manager();
  auto device = [&](std::string_view name) {
    CaptureRequest request;
    request.path = resolve_camera(manager->manager, name, cameras);
    request.pixel_format = pixel_format;
    request.width = width;
    request.height = height;
    request.fps = fps;
    return std::make_unique<LibcameraDevice>(manager, request);
  };
  const auto comma = cameras.find(',');
  if (comma == std::string_view::npos) return std::make_unique<SideBySideSource>(device(cameras), options);
  return std::make_unique<PairedSource>(device(cameras.substr(0, comma)), device(cameras.substr(comma + 1)), options);
}

}  // namespace sh::platform

#include "link/pose_link.hpp"

#include <algorithm>

#ifndef STEREOHAND_FIRMWARE_VERSION
#define STEREOHAND_FIRMWARE_VERSION "unknown"
#endif
#ifndef STEREOHAND_BOARD_NAME
#define STEREOHAND_BOARD_NAME "pc"
#endif

namespace sh::link {
namespace {

constexpr auto kStatusEvery = std::chrono::seconds(1);
constexpr auto kHelloEvery = std::chrono::seconds(2);
// A service's stop has a second; a device that takes nothing in this time is stalled.
constexpr auto kLastFlush = std::chrono::milliseconds(300);

std::uint32_t to_micros(double seconds) {
  return static_cast<std::uint32_t>(std::clamp(seconds * 1e6, 0.0, 4e9));
}

State link_state(track::TrackState s) {
  switch (s) {
    case track::TrackState::tracking: return State::tracking;
    case track::TrackState::lost: return State::lost;
    case track::TrackState::searching: break;
  }
  return State::searching;
}

Camera link_camera(CameraState s) {
  switch (s) {
    case CameraState::streaming: return Camera::streaming;
    case CameraState::stalled: return Camera::stalled;
    case CameraState::lost: return Camera::lost;
    case CameraState::none: break;
  }
  return Camera::none;
}

}  // namespace

Hello make_hello(int width, int height, float fx, float fy, float cx, float cy, float baseline_mm) {
  Hello h;
  h.firmware = std::string_view(STEREOHAND_FIRMWARE_VERSION);
  h.board = std::string_view(STEREOHAND_BOARD_NAME);
  h.width = static_cast<std::uint16_t>(width);
  h.height = static_cast<std::uint16_t>(height);
  h.fx = fx;
  h.fy = fy;
  h.cx = cx;
  h.cy = cy;
  h.baseline_mm = baseline_mm;
  return h;
}

void PoseLink::Window::add(double seconds) {
  // Beyond 256 frames in a second the window keeps the latest ones.
  samples[static_cast<std::size_t>(count % static_cast<int>(samples.size()))] = to_micros(seconds);
  ++count;
}

StageLatency PoseLink::Window::take() {
  const int n = std::min(count, static_cast<int>(samples.size()));
  count = 0;
  if (n == 0) return {};
  const auto end = samples.begin() + n;
  const auto mid = samples.begin() + n / 2;
  std::nth_element(samples.begin(), mid, end);
  return {*mid, *std::max_element(samples.begin(), end)};
}

PoseLink::PoseLink(LinkWriter& writer, const Hello& hello)
    : writer_(writer),
      hello_(hello),
      next_status_(Clock::now() + kStatusEvery),
      next_hello_(Clock::now() + kHelloEvery) {}

std::uint64_t PoseLink::micros(Clock::time_point t) {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(t.time_since_epoch()).count());
}

void PoseLink::queue(Message m, std::int64_t captured_ns) {
  m.seq = seq_++;
  encode(m, frame_);
  writer_.push(frame_, captured_ns);
}

void PoseLink::send_hello_if_due(Clock::time_point now) {
  if (!writer_.take_opened() && now < next_hello_) return;
  queue({0, micros(now), hello_});
  next_hello_ = now + kHelloEvery;
}

void PoseLink::frame(const FrameOutcome& o) {
  const auto now = Clock::now();
  send_hello_if_due(now);
  // A stale frame's pose went out with its fresh one: the host sees the camera's trouble
  // in the status instead.
  if (!o.frame.stale) send_hand(o);
  note_source(o.health);
  unreported_ = true;
  if (writer_.take_status_request() || now >= next_status_) send_status(now);
}

void PoseLink::idle() {
  const auto now = Clock::now();
  send_hello_if_due(now);
  if (writer_.take_status_request() || now >= next_status_) send_status(now);
}

void PoseLink::note_profile(Profile profile) {
  const auto now = Clock::now();
  send_hello_if_due(now);
  status_.profile = profile;
  send_status(now);
}

void PoseLink::send_hand(const FrameOutcome& o) {
  const track::TrackResult& r = o.result;
  HandPose& hand = message_.body.emplace<HandPose>();
  hand.joints_mm = r.smoothed;
  hand.pose = r.pose;
  hand.size = r.shape.scale;
  hand.hand = r.shape.side == track::Handedness::right ? Hand::right : Hand::left;
  hand.state = link_state(r.state);
  hand.confidence = r.confidence;
  hand.latency_us = to_micros(o.seconds);
  message_.t_us = static_cast<std::uint64_t>(std::max<std::int64_t>(o.frame.timestamp_ns, 0) / 1000);
  queue(message_, o.frame.timestamp_ns);

  ++status_.frames_out;
  const bool tracking = r.state == track::TrackState::tracking;
  status_.tracking_losses += was_tracking_ && !tracking;
  was_tracking_ = tracking;
  const StageSeconds& s = o.stages;
  for (const auto& [stage, seconds] :
       {std::pair{Stage::skin, s.skin}, std::pair{Stage::stereo, s.stereo}, std::pair{Stage::segment, s.segment},
        std::pair{Stage::track, s.track}, std::pair{Stage::frame, o.seconds}})
    windows_[static_cast<std::size_t>(stage)].add(seconds);
}

void PoseLink::note_source(const SourceHealth& h) {
  status_.dropped_camera = h.drops.camera;
  status_.dropped_pairing = h.drops.pairing;
  status_.frames_in = status_.frames_out + h.drops.pairing;  // what the cameras delivered
  status_.camera = link_camera(h.camera);
  status_.camera_losses = h.losses;
  status_.camera_reopens = h.reopens;
  status_.camera_trouble = h.trouble;
}

void PoseLink::send_status(Clock::time_point now) {
  for (int i = 0; i < kStages; ++i) status_.latency[i] = windows_[i].take();
  status_.dropped_link = writer_.dropped();
  status_.link_drops = writer_.failures();
  status_.commands_taken = writer_.commands_taken();
  status_.commands_refused = writer_.commands_refused();
  status_.cpu_temp_c = thermometer_.celsius();
  queue({0, micros(now), status_});
  next_status_ = now + kStatusEvery;
  unreported_ = false;
}

void PoseLink::finish() {
  if (unreported_) send_status(Clock::now());
  writer_.flush(kLastFlush);
}

}  // namespace sh::link

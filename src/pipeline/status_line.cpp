#include "pipeline/status_line.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace sh {
namespace {

const char* state_name(track::TrackState s) {
  switch (s) {
    case track::TrackState::tracking: return "tracking";
    case track::TrackState::lost: return "lost";
    case track::TrackState::searching: break;
  }
  return "searching";
}

struct JointError {
  float mean = 0;  // mm over the 21 joints
  float max = 0;
};

JointError joint_error(const HandJoints& a, const HandJoints& b) {
  JointError e;
  for (int j = 0; j < track::kJoints; ++j) {
    const float d = std::hypot(a[j][0] - b[j][0], a[j][1] - b[j][1], a[j][2] - b[j][2]);
    e.mean += d / track::kJoints;
    e.max = std::max(e.max, d);
  }
  return e;
}

}  // namespace

StatusLine::StatusLine(std::FILE* out, int frames, bool terminal) : out_(out), frames_(frames), terminal_(terminal) {}

void StatusLine::frame(const FrameOutcome& o) {
  const float error = o.frame.stale ? -1 : add(o);
  stale_ += o.frame.stale;
  if (terminal_ || o.number % 30 == 29 || o.number + 1 == frames_) print_frame(o, error);
}

float StatusLine::add(const FrameOutcome& o) {
  stereo_share_ += o.stereo_share;
  disparities_ += o.disparities;
  seconds_ += o.seconds;
  ++done_;
  tracking_ += o.result.state == track::TrackState::tracking;
  if (!o.frame.has_joints) return -1;
  const JointError e = joint_error(o.result.smoothed, o.frame.joints);
  error_sum_ += e.mean;
  ++with_truth_;
  below20_ += e.max < 20;
  below50_ += e.max < 50;
  return e.mean;
}

void StatusLine::print_frame(const FrameOutcome& o, float error_mm) {
  std::fprintf(out_, "%sframe %4lld", terminal_ ? "\r" : "", static_cast<long long>(o.number + 1));
  if (frames_ > 0) std::fprintf(out_, "/%d", frames_);
  std::fprintf(out_, "  %5.1f fps  ", seconds_ > 0 ? done_ / seconds_ : 0.0);
  if (o.frame.stale)  // padded to a result's width, which a terminal's line overwrites
    std::fprintf(out_, "%-31s", o.health.camera == CameraState::lost ? "stale: camera lost" : "stale: no fresh frame");
  else
    print_result(o.result, error_mm);
  std::fprintf(out_, terminal_ ? "   " : "\n");
  std::fflush(out_);
}

void StatusLine::print_result(const track::TrackResult& r, float error_mm) {
  // The hand the tracker found, while it tracks one.
  const bool tracking = r.state == track::TrackState::tracking;
  const char* hand = !tracking ? "" : r.shape.side == track::Handedness::left ? " left" : " right";
  std::fprintf(out_, "%s%-*s  confidence %.2f", state_name(r.state),
               14 - static_cast<int>(std::strlen(state_name(r.state))), hand, r.confidence);
  if (error_mm >= 0) std::fprintf(out_, "  error %6.1f mm", error_mm);
}

void StatusLine::finish() {
  if (terminal_) std::fprintf(out_, "\n");
  if (stale_) std::fprintf(out_, "%d stale frames (a camera's last frame again), not processed again\n", stale_);
  if (done_ == 0) {
    std::fprintf(out_, "no frame processed\n");
    return;
  }
  std::fprintf(out_, "%d frames, %.1f frames/s (%.0f ms per frame), tracking in %.0f %% of them\n", done_,
               done_ / seconds_, 1000 * seconds_ / done_, 100.0 * tracking_ / done_);
  std::fprintf(out_, "the stereo matched %.0f %% of the image (the hand's region) and %.0f disparities on average\n",
               100.0 * stereo_share_ / done_, disparities_ / done_);
  if (with_truth_)
    std::fprintf(out_,
                 "against the ground truth: mean joint error %.1f mm; max joint error < 20 mm in %.0f %%, < 50 mm in "
                 "%.0f %% of the frames\n",
                 error_sum_ / with_truth_, 100.0 * below20_ / with_truth_, 100.0 * below50_ / with_truth_);
}

}  // namespace sh

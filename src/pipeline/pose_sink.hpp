#pragma once
#include <cstdint>

#include "input/stereo_source.hpp"
#include "pipeline/hand_pipeline.hpp"
#include "track/tracker.hpp"

namespace sh {

// What one frame gave, as the sinks see it. A stale frame (frame.stale) is not processed
// again: its result is the last fresh frame's (the tracker's initial one before any), and
// the pipeline's figures (seconds, share, disparities, stages) are 0.
struct FrameOutcome {
  const StereoFrame& frame;
  const track::TrackResult& result;
  std::int64_t number = 0;  // frames before this one in the run, stale ones included
  double seconds = 0;       // the pipeline's time on this frame
  double stereo_share = 0;  // share of the image the stereo matched
  int disparities = 0;      // disparities it searched
  StageSeconds stages{};
  SourceHealth health{};  // the source's, so far
};

// Where poses go: the status line, the overlay PNG, the serial link. A sink sees every
// frame in order, then finish() once after the last.
class PoseSink {
 public:
  virtual ~PoseSink() = default;
  virtual void frame(const FrameOutcome& outcome) = 0;
  virtual void finish() {}
};

}  // namespace sh

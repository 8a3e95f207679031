#pragma once
#include "input/stereo_source.hpp"
#include "pipeline/hand_pipeline.hpp"
#include "track/tracker.hpp"

namespace sh {

// What one frame gave, as the sinks see it.
struct FrameOutcome {
  const StereoFrame& frame;
  const track::TrackResult& result;
  int number = 0;           // frames before this one in the run
  double seconds = 0;       // the pipeline's time on this frame
  double stereo_share = 0;  // share of the image the stereo matched
  int disparities = 0;      // disparities it searched
  StageSeconds stages{};
  SourceDrops drops{};  // the source's, so far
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

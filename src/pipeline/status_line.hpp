#pragma once
#include <cstdio>

#include "pipeline/pose_sink.hpp"

namespace sh {

// The main job's report on `out`: per frame the number, rate, tracking state and error
// against the ground truth where the frame has it, or why it is stale (every frame on a
// terminal, else every 30th and the last), then a summary of the run. The figures are of
// the fresh frames.
class StatusLine final : public PoseSink {
 public:
  StatusLine(std::FILE* out, int frames, bool terminal);  // frames 0: no known end
  void frame(const FrameOutcome& outcome) override;
  void finish() override;

 private:
  // The fresh frame's figures added to the run's; its mean joint error, -1 without truth.
  float add(const FrameOutcome& outcome);
  void print_frame(const FrameOutcome& outcome, float error_mm);
  void print_result(const track::TrackResult& result, float error_mm);

  std::FILE* out_;
  int frames_;
  bool terminal_;
  int done_ = 0;  // fresh frames
  int stale_ = 0;
  int tracking_ = 0;
  double seconds_ = 0;
  double stereo_share_ = 0;
  double disparities_ = 0;
  int with_truth_ = 0;
  double error_sum_ = 0;
  int below20_ = 0;
  int below50_ = 0;
};

}  // namespace sh

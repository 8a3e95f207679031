#pragma once
#include <string>

#include "input/rig.hpp"
#include "pipeline/pose_sink.hpp"

namespace sh {

// The model's spheres (green) and skeleton (yellow; the ground truth's in red where the
// frame has it) over the left image.
ImageU8 draw_overlay(const ImageU8& left, const track::TrackResult& result, const StereoRig& rig,
                     const HandJoints* truth);

// Writes the overlay of one frame to a PNG and, when that frame came, names it at the end.
class OverlayPng final : public PoseSink {
 public:
  OverlayPng(std::string path, int frame, const StereoRig& rig);
  void frame(const FrameOutcome& outcome) override;
  void finish() override;

 private:
  std::string path_;
  int frame_;
  StereoRig rig_;
  bool written_ = false;
};

}  // namespace sh

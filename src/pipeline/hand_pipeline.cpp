#include "pipeline/hand_pipeline.hpp"

namespace sh {

track::CameraModel HandPipeline::camera(const StereoRig& rig) {
  return {rig.width, rig.height, rig.fx, rig.fy, rig.cx, rig.cy};
}

HandPipeline::HandPipeline(const StereoRig& rig, const StereoConfig& stereo, StereoKind kind, const SkinModel& skin,
                           const track::TrackerConfig& tracker, track::Handedness side,
                           const ConstrainedConfig& pulls)
    : rig_(rig),
      skin_(skin),
      traditional_(kind == StereoKind::traditional ? std::make_unique<TraditionalStereo>(stereo) : nullptr),
      constrained_(kind == StereoKind::constrained ? std::make_unique<ConstrainedStereo>(stereo, pulls) : nullptr),
      window_(stereo),
      segmenter_(rig.width, rig.height, rig.fx * rig.baseline_mm),
      tracker_(camera(rig), tracker, side),
      skin_probability_(rig.width, rig.height),
      depth_mm_(rig.width, rig.height) {
  rig.validate();
}

HandPipeline::~HandPipeline() = default;

const ImageU8& HandPipeline::skin(const ImageU8& left) {
  skin_.lookup(left, skin_probability_);
  return skin_probability_;
}

const ImageF32& HandPipeline::disparity(const ImageU8& left, const ImageU8& right) {
  return constrained_ ? constrained_->compute(left, right, skin_probability_)
                      : traditional_->compute(left, right).disparity;
}

void HandPipeline::follow_hand(const ImageU8& mask, const ImageF32& disparity) {
  const int d = window_.follow(mask, disparity);
  if (constrained_)
    constrained_->set_min_disparity(d);
  else
    traditional_->set_min_disparity(d);
}

int HandPipeline::min_disparity() const {
  return (constrained_ ? constrained_->config() : traditional_->config()).min_disparity;
}

const ImageF32& HandPipeline::depth_from_disparity(const ImageF32& disparity) {
  const float focal_baseline = rig_.fx * rig_.baseline_mm;
  for (std::size_t i = 0; i < depth_mm_.pixels.size(); ++i) {
    const float d = disparity.pixels[i];
    depth_mm_.pixels[i] = d > 0 ? focal_baseline / d : 0.0f;
  }
  return depth_mm_;
}

const track::TrackResult& HandPipeline::process(const ImageU8& left, const ImageU8& right) {
  skin(left);
  const ImageF32& d = disparity(left, right);
  const ImageU8& mask = segment(d);
  const track::TrackResult& result = tracker_.track(mask, depth_from_disparity(d));
  follow_hand(mask, d);
  return result;
}

}  // namespace sh

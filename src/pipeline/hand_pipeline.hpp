#pragma once
#include <memory>

#include "input/rig.hpp"
#include "segment/hand_segmenter.hpp"
#include "skin/skin_model.hpp"
#include "stereo/constrained_stereo.hpp"
#include "stereo/disparity_window.hpp"
#include "track/tracker.hpp"

namespace sh {

// One frame of the whole path after capture: skin lookup -> stereo (the paper's
// constrained matching, or the traditional pass alone) -> skin x depth hand mask ->
// depth in mm on the hand -> tracking. The stereo then follows the hand: its search
// window (DisparityWindow, narrowed to the hand), and the region it matches, the hand's
// box grown by region_margin px on each side. With no hand the next frame searches the
// configured window over the whole image; with a hand that comes within region_edge px
// of the region's edge (it may go on beyond it, where the disparities fade), the whole
// image. While the segmenter doubts the region it follows (it fell to the face behind a
// hand that left the view), every look_around_every frames the whole image is matched
// over the configured window and the segmenter looks for a nearer hand: one that comes
// back is taken again within a second at 30 frames/s. Only then: a frame over the whole
// window matches the hand itself worse. All buffers are sized here; process() does not
// allocate.
enum class StereoKind { traditional, constrained };

// Where the last frame's time went, in seconds.
struct StageSeconds {
  double skin = 0, stereo = 0, segment = 0, track = 0;
};

class HandPipeline {
 public:
  // `pulls`: the constrained stereo's pulls (unused by the traditional kind).
  HandPipeline(const StereoRig& rig, const StereoConfig& stereo, StereoKind kind, const SkinModel& skin,
               const track::TrackerConfig& tracker, std::optional<track::Handedness> side = std::nullopt,
               const ConstrainedConfig& pulls = {});
  ~HandPipeline();

  const track::TrackResult& process(const ImageU8& left, const ImageU8& right);
  // The stages one by one, in this order, for evaluations that swap one input for
  // ground truth.
  const ImageU8& skin(const ImageU8& left);
  const ImageF32& disparity(const ImageU8& left, const ImageU8& right);  // after skin()
  // A switch to a nearer hand starts the tracker's search on it.
  const ImageU8& segment(const ImageF32& disparity);
  const ImageF32& depth_from_disparity(const ImageF32& disparity);
  // Moves the next frame's disparity window and stereo region after this frame's hand mask.
  void follow_hand(const ImageU8& mask, const ImageF32& disparity);
  SearchWindow search_window() const;
  const StageSeconds& stage_seconds() const { return stage_seconds_; }
  const Rect& stereo_region() const;

  // The hand's motion between frames (up to 14 px at 30 frames/s on the synthetic
  // Random motion) plus the reach of the costs into the filter (about 30 px at the live
  // r = 11 and 9x7 census), so that the hand's disparities are those of the whole image.
  static constexpr int region_margin = 48;
  static constexpr int region_edge = 16;
  static constexpr int look_around_every = 30;

  track::Tracker& tracker() { return tracker_; }
  const ImageU8& skin_probability() const { return skin_probability_; }
  const HandSegmenter& segmenter() const { return segmenter_; }
  const ImageF32& depth_mm() const { return depth_mm_; }
  static track::CameraModel camera(const StereoRig& rig);
  void account(BufferList& buffers) const;
  const ThreadPool& stereo_pool() const { return constrained_ ? constrained_->pool() : traditional_->pool(); }

 private:
  StereoRig rig_;
  SkinModel skin_;
  std::unique_ptr<TraditionalStereo> traditional_;
  std::unique_ptr<ConstrainedStereo> constrained_;
  DisparityWindow window_;
  HandSegmenter segmenter_;
  track::Tracker tracker_;
  ImageU8 skin_probability_;
  ImageF32 depth_mm_;
  StageSeconds stage_seconds_;
  int frames_since_look_ = 0;
};

}  // namespace sh

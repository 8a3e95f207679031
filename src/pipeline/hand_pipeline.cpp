#include "pipeline/hand_pipeline.hpp"

#include <algorithm>
#include <chrono>

#include "core/buffer_list.hpp"

namespace sh {

track::CameraModel HandPipeline::camera(const StereoRig& rig) {
  return {rig.width, rig.height, rig.fx, rig.fy, rig.cx, rig.cy};
}

HandPipeline::HandPipeline(const StereoRig& rig, const StereoConfig& stereo, StereoKind kind, const SkinModel& skin,
                           const track::TrackerConfig& tracker, std::optional<track::Handedness> side,
                           const ConstrainedConfig& pulls)
    : rig_(rig),
      skin_(skin),
      traditional_(kind == StereoKind::traditional ? std::make_unique<TraditionalStereo>(stereo) : nullptr),
      constrained_(kind == StereoKind::constrained ? std::make_unique<ConstrainedStereo>(stereo, pulls) : nullptr),
      window_(stereo, WindowFit::narrow),
      segmenter_(rig.width, rig.height, rig.fx * rig.baseline_mm),
      tracker_(camera(rig), tracker, side),
      skin_probability_(rig.width, rig.height),
      depth_mm_(rig.width, rig.height) {
  rig.validate();
}

HandPipeline::~HandPipeline() = default;

void HandPipeline::account(BufferList& buffers) const {
  buffers.add("skin probability", skin_probability_);
  {
    auto section = buffers.section("stereo");
    if (constrained_) constrained_->account(buffers);
    if (traditional_) traditional_->account(buffers);
  }
  window_.account(buffers);
  segmenter_.account(buffers);
  buffers.add("depth", depth_mm_);
  auto section = buffers.section("tracker");
  tracker_.account(buffers);
}

const ImageU8& HandPipeline::skin(const ImageU8& left) {
  skin_.lookup(left, skin_probability_);
  return skin_probability_;
}

const ImageF32& HandPipeline::disparity(const ImageU8& left, const ImageU8& right) {
  return constrained_ ? constrained_->compute(left, right, skin_probability_)
                      : traditional_->compute(left, right).disparity;
}

namespace {

// The mask's bounding box; empty if the mask is.
Rect mask_box(const ImageU8& mask) {
  Rect box{mask.width, mask.height, 0, 0};
  for (int y = 0; y < mask.height; ++y) {
    const std::uint8_t* row = mask.row(y);
    for (int x = 0; x < mask.width; ++x)
      if (row[x]) {
        box.x0 = std::min(box.x0, x);
        box.x1 = std::max(box.x1, x + 1);
        box.y0 = std::min(box.y0, y);
        box.y1 = y + 1;
      }
  }
  return box;
}

Rect next_region(const Rect& hand, const Rect& region, int width, int height) {
  const Rect whole = Rect::whole(width, height);
  if (hand.empty()) return whole;
  const int e = HandPipeline::region_edge;
  const bool cut = (hand.x0 < region.x0 + e && region.x0 > 0) || (hand.y0 < region.y0 + e && region.y0 > 0) ||
                   (hand.x1 > region.x1 - e && region.x1 < width) || (hand.y1 > region.y1 - e && region.y1 < height);
  if (cut) return whole;
  const int m = HandPipeline::region_margin;
  return {std::max(0, hand.x0 - m), std::max(0, hand.y0 - m), std::min(width, hand.x1 + m),
          std::min(height, hand.y1 + m)};
}

}  // namespace

const ImageU8& HandPipeline::segment(const ImageF32& disparity) {
  const ImageU8& mask =
      segmenter_.segment(skin_probability_, disparity, constrained_ ? &constrained_->unsupported() : nullptr);
  if (segmenter_.switched()) tracker_.reset();
  return mask;
}

void HandPipeline::follow_hand(const ImageU8& mask, const ImageF32& disparity) {
  SearchWindow w = window_.follow(mask, disparity);
  const Rect hand = mask_box(mask);
  Rect region = next_region(hand, stereo_region(), rig_.width, rig_.height);
  // Without a hand every frame looks.
  frames_since_look_ = hand.empty() || !segmenter_.doubtful() ? 0 : frames_since_look_ + 1;
  if (frames_since_look_ >= look_around_every) {
    frames_since_look_ = 0;
    w = window_.configured();
    region = Rect::whole(rig_.width, rig_.height);
    segmenter_.look_around();
  }
  if (constrained_) {
    constrained_->set_window(w.min_disparity, w.num_disparities);
    constrained_->set_hand_floor(window_.hand_floor());
    constrained_->set_region(region);
  } else {
    traditional_->set_window(w.min_disparity, w.num_disparities);
    traditional_->set_region(region);
  }
}

SearchWindow HandPipeline::search_window() const {
  const StereoConfig& c = constrained_ ? constrained_->config() : traditional_->config();
  return {c.min_disparity, c.num_disparities};
}

const Rect& HandPipeline::stereo_region() const {
  return constrained_ ? constrained_->region() : traditional_->region();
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
  using clock = std::chrono::steady_clock;
  const auto since = [](clock::time_point& t) {
    const auto now = clock::now();
    const double s = std::chrono::duration<double>(now - t).count();
    t = now;
    return s;
  };
  auto t = clock::now();
  skin(left);
  stage_seconds_.skin = since(t);
  const ImageF32& d = disparity(left, right);
  stage_seconds_.stereo = since(t);
  const ImageU8& mask = segment(d);
  stage_seconds_.segment = since(t);
  const track::TrackResult& result = tracker_.track(mask, depth_from_disparity(d));
  follow_hand(mask, d);
  stage_seconds_.track = since(t);
  return result;
}

}  // namespace sh

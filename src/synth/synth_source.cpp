#include "synth/synth_source.hpp"

#include <cmath>
#include <utility>

#include "core/error.hpp"
#include "synth/rng.hpp"

namespace sh::synth {
namespace {

constexpr std::int64_t kFramePeriodNs = 1'000'000'000 / 30;

std::uint64_t session_key(const SynthOptions& o) {
  return key(o.seed, static_cast<std::uint64_t>(o.background));
}

// The two sensors respond differently (paper, Sec. 3): gains, white balance, offset and
// gamma drawn per session.
CameraResponse draw_response(Random& rng, bool right) {
  CameraResponse r;
  const float gain = 0.72f * (right ? (rng.uniform() < 0.5f ? rng.uniform(0.78f, 0.88f) : rng.uniform(1.1f, 1.2f))
                                    : rng.uniform(0.95f, 1.05f));
  for (int c = 0; c < 3; ++c) r.gain[c] = gain * rng.uniform(0.93f, 1.07f);
  r.offset = right ? rng.uniform(0.02f, 0.05f) : rng.uniform(0.0f, 0.02f);
  r.gamma = right ? rng.uniform(1.8f, 2.0f) : rng.uniform(2.1f, 2.3f);
  return r;
}

}  // namespace

Subject parse_subject(const std::string& name) {
  if (name == "drawn") return Subject::drawn;
  if (name == "stb") return Subject::stb;
  if (name == "edge") return Subject::edge;
  throw Error("unknown subject '" + name + "': expected drawn, stb or edge");
}

std::string to_string(Subject s) {
  switch (s) {
    case Subject::drawn: return "drawn";
    case Subject::stb: return "stb";
    case Subject::edge: return "edge";
  }
  return "";
}

void SynthOptions::validate() const {
  rig.validate();
  if (frames < 1) throw Error("--frames must be at least 1; got " + std::to_string(frames));
  if (training_frames < 1) throw Error("--training-frames must be at least 1; got " + std::to_string(training_frames));
  if (hand_scale != 0 && !(hand_scale >= 0.5f && hand_scale <= 1.5f))
    throw Error("hand scale must lie in 0.5 .. 1.5; got " + std::to_string(hand_scale));
  if (!(skin_texture >= 0.0f && skin_texture <= 0.5f))
    throw Error("--skin-texture must lie in 0 .. 0.5; got " + std::to_string(skin_texture));
  if (!(std::abs(render.misalign_px) <= 5.0f))
    throw Error("vertical misalignment must lie within +-5 px; got " + std::to_string(render.misalign_px));
}

SynthOptions SynthOptions::training() const {
  SynthOptions t = *this;
  t.motion = Motion::training;
  t.frames = training_frames;
  return t;
}

SynthSequence::SynthSequence(const SynthOptions& options)
    : options_(validated(options)),
      scene_({options.background, options.seed, options.side, options.sleeve, options.motion == Motion::training,
              options.skin_texture},
             options.rig),
      poses_(options.motion, key(session_key(options), static_cast<std::uint64_t>(options.motion)), options.side) {
  Random rng(key(session_key(options), 0x5E55));
  shape_.side = options.side;
  const ProportionRange& range = proportion_range();
  shape_.scale = options.hand_scale > 0 ? options.hand_scale : rng.uniform(range.scale_lo, range.scale_hi);
  // Its own key, so that the responses below stay what they were before subjects varied.
  const std::uint64_t subject = key(session_key(options), 0x5B1EC7);
  if (options.subject == Subject::drawn) shape_.proportions = draw_proportions(subject);
  if (options.subject == Subject::edge) {
    shape_.proportions = edge_proportions(subject);
    if (options.hand_scale == 0) shape_.scale = uniform(key(subject, 0x5CA1E)) < 0.5f ? range.scale_lo : range.scale_hi;
  }
  response_[0] = draw_response(rng, false);
  response_[1] = draw_response(rng, true);
  skin_shift_ =
      options.motion == Motion::training
          ? 0.0f
          : uniform(key(session_key(options), 0x5C1, static_cast<std::uint64_t>(options.motion)), -0.05f, 0.05f);
}

SynthTruth SynthSequence::truth(int frame, float hand_drop_mm) const {
  SynthTruth t;
  t.pose = poses_.at(frame);
  t.pose[ty] += hand_drop_mm;
  t.hand_scale = shape_.scale;
  t.proportions = shape_.proportions;
  t.geometry = pose_hand(t.pose, shape_);
  t.joints = t.geometry.joints;
  return t;
}

SynthTruth SynthSequence::render(int frame, Renderer& renderer, RenderedFrame& out, float hand_drop_mm) const {
  const SynthTruth t = truth(frame, hand_drop_mm);
  FrameScene scene;
  scene_.compose(t.geometry, frame, skin_shift_, scene);
  renderer.render(scene, response_[0], response_[1], key(session_key(options_), 0x9015E, frame), out);
  return t;
}

RenderedFrame make_rendered_frame(const StereoRig& rig) {
  RenderedFrame f;
  f.left = ImageU8(rig.width, rig.height, 3);
  f.right = ImageU8(rig.width, rig.height, 3);
  f.depth_mm = ImageU16(rig.width, rig.height);
  f.disparity = ImageF32(rig.width, rig.height);
  f.parts = ImageU8(rig.width, rig.height);
  f.mask = ImageU8(rig.width, rig.height);
  return f;
}

SynthSource::SynthSource(const SynthOptions& options)
    : sequence_(options), renderer_(options.rig, options.render), rendered_(make_rendered_frame(options.rig)) {
  RenderedFrame spare = make_rendered_frame(options.rig);
  frame_.left = std::move(spare.left);
  frame_.right = std::move(spare.right);
  frame_.depth_mm = std::move(spare.depth_mm);
  frame_.mask = std::move(spare.mask);
  frame_.disparity = std::move(spare.disparity);
}

const StereoFrame* SynthSource::next() {
  if (next_ >= sequence_.options().frames) return nullptr;
  const SynthTruth t = sequence_.render(next_, renderer_, rendered_);
  // Hand the rendered buffers to the frame and take its previous ones back for reuse.
  std::swap(frame_.left, rendered_.left);
  std::swap(frame_.right, rendered_.right);
  std::swap(frame_.depth_mm, rendered_.depth_mm);
  std::swap(frame_.mask, rendered_.mask);
  std::swap(frame_.disparity, rendered_.disparity);
  frame_.index = next_;
  frame_.timestamp_ns = next_ * kFramePeriodNs;
  frame_.has_joints = frame_.has_depth = frame_.has_mask = frame_.has_disparity = frame_.has_pose = true;
  frame_.joints = t.joints;
  frame_.pose = t.pose;
  frame_.hand_scale = t.hand_scale;
  ++next_;
  return &frame_;
}

void SynthSource::account(BufferList& buffers) const {
  auto section = buffers.section("scene");
  sequence_.account(buffers);
  renderer_.account(buffers);
  const RenderedFrame& r = rendered_;
  buffers.add("rendered frame", heap_bytes(r.left) + heap_bytes(r.right) + heap_bytes(r.depth_mm) +
                                    heap_bytes(r.disparity) + heap_bytes(r.parts) + heap_bytes(r.mask));
  frame_.account(buffers);
}

}  // namespace sh::synth

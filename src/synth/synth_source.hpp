#pragma once
#include <cstdint>
#include <string>

#include "input/rig.hpp"
#include "input/stereo_source.hpp"
#include "synth/motion.hpp"
#include "synth/render.hpp"
#include "synth/scene.hpp"

namespace sh::synth {

// Whose hand: drawn from the population per session, the STB subject's, or a subject at
// the population's edge (every proportion at one end of its range).
enum class Subject { drawn, stb, edge };
Subject parse_subject(const std::string& name);  // throws sh::Error
std::string to_string(Subject s);

struct SynthOptions {
  Background background = Background::b1;
  Motion motion = Motion::counting;
  int frames = 1500;
  std::uint64_t seed = 1;
  StereoRig rig;                       // STB's Bumblebee2 unless given
  Handedness side = Handedness::left;  // STB's subjects show the left hand
  float hand_scale = 0;                // 0: drawn per session, 0.9 .. 1.1 (edge: one end)
  Subject subject = Subject::drawn;
  bool sleeve = true;  // dark sleeve from the wrist, else a bare forearm
  // The skin's texture (relative albedo variation): at 0.18 the palm's texture matches
  // the real STB frame's (docs/PERFORMANCE.md, "The skin's texture"); 0 is plain skin.
  float skin_texture = 0.18f;
  int training_frames = 100;  // the skin-model training sequence's length
  RenderOptions render;

  void validate() const;  // throws sh::Error naming the bad option
  std::string sequence_name() const { return to_string(background) + to_string(motion); }
  SynthOptions training() const;  // the same session's skin-model training sequence
};

// The ground truth of one frame.
struct SynthTruth {
  HandPose pose;
  float hand_scale;
  HandProportions proportions;
  HandJoints joints;
  HandGeometry geometry;
};

// A synthetic sequence as a pure function of its options and the frame number.
class SynthSequence {
 public:
  explicit SynthSequence(const SynthOptions& options);
  void account(BufferList& buffers) const { scene_.account(buffers); }
  const SynthOptions& options() const { return options_; }
  // The hand and its arm lowered by `hand_drop_mm` (out of view beyond some 300 mm): a
  // hand that has left the view.
  SynthTruth truth(int frame, float hand_drop_mm = 0) const;
  // Renders a frame and returns its ground truth (posed once for both).
  SynthTruth render(int frame, Renderer& renderer, RenderedFrame& out, float hand_drop_mm = 0) const;
  const CameraResponse& response(int camera) const { return response_[camera]; }

 private:
  SynthOptions options_;
  SceneModel scene_;
  PoseSequence poses_;
  HandShape shape_;
  float skin_shift_;
  CameraResponse response_[2];
};

RenderedFrame make_rendered_frame(const StereoRig& rig);

// The same sequence live, as a frame source (fixed memory after construction).
class SynthSource final : public StereoSource {
 public:
  explicit SynthSource(const SynthOptions& options);
  int width() const override { return sequence_.options().rig.width; }
  int height() const override { return sequence_.options().rig.height; }
  const StereoFrame* next() override;
  void account(BufferList& buffers) const override;
  const SynthSequence& sequence() const { return sequence_; }

 private:
  SynthSequence sequence_;
  Renderer renderer_;
  RenderedFrame rendered_;
  StereoFrame frame_;
  int next_ = 0;
};

}  // namespace sh::synth

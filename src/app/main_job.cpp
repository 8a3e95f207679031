// The main job: skin-model training, then hand tracking frame by frame, on a live
// synthetic scene (default) or replayed STB-layout data.
#include "app/main_job.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/error.hpp"
#include "pipeline/overlay.hpp"
#include "pipeline/runner.hpp"
#include "pipeline/status_line.hpp"
#include "skin/skin_training.hpp"
#include "stereo/hand_stereo.hpp"
#include "synth/synth_source.hpp"
#ifdef STEREOHAND_HAVE_STB
#include "app/stb_training.hpp"
#endif

namespace sh::app {
namespace {

namespace fs = std::filesystem;

// A source, the skin model for it and what the pipeline needs to know of it.
struct Input {
  std::unique_ptr<StereoSource> source;
  SkinModel skin;
  StereoRig rig;
  int frames = 0;
  track::Handedness side = track::Handedness::left;
};

// Checked before the training phase, which takes a while.
void check_overlay_frame(int frame, int frames) {
  if (frame >= frames) throw Error("--overlay-frame " + std::to_string(frame) + " is past the last frame");
}

// A board trains once per scene: a saved model that loads replaces the training phase; one
// that does not (missing, corrupt, another version) is reported and trained anew.
bool load_skin_model(const std::string& path, SkinModel& model) {
  if (path.empty() || !fs::exists(path)) return false;
  try {
    model = SkinModel::load(path);
    std::printf("skin model loaded from %s\n", path.c_str());
    return true;
  } catch (const Error& e) {
    std::printf("warning: %s; training a new one\n", e.what());
    return false;
  }
}

void save_skin_model(const std::string& path, const SkinModel& model) {
  if (path.empty()) return;
  model.save(path);
  std::printf("skin model saved to %s\n", path.c_str());
}

Input open_synth(const MainJobOptions& a) {
  const std::vector<synth::Background> backgrounds = a.synth.background_list();
  if (backgrounds.size() != 1) throw Error("--background: run takes one background");
  synth::SynthOptions o = a.synth.base();
  o.background = backgrounds[0];
  o.motion = a.synth.motion_list().front();
  if (a.training_frames < 2) throw Error("--training-frames must be at least 2");
  o.training_frames = a.training_frames;
  o.validate();
  check_overlay_frame(a.overlay_frame, o.frames);
  Input in;
  if (!load_skin_model(a.skin_model, in.skin)) {
    synth::SynthSource training(o.training());
    std::printf("training the skin model on %d frames of %s\n", a.training_frames,
                o.training().sequence_name().c_str());
    in.skin = train_skin_model(training, a.training_frames, "the training phase");
    save_skin_model(a.skin_model, in.skin);
  }
  in.source = std::make_unique<synth::SynthSource>(o);
  in.rig = o.rig;
  in.frames = o.frames;
  in.side = o.side == synth::Handedness::left ? track::Handedness::left : track::Handedness::right;
  return in;
}

Input open_stb(const MainJobOptions& a, const std::string& dir) {
#ifdef STEREOHAND_HAVE_STB
  auto replay = std::make_unique<StbReplay>(dir);
  Input in;
  in.rig = replay->rig();
  in.frames = std::min(replay->frames(), a.synth.frames);
  check_overlay_frame(a.overlay_frame, in.frames);
  const std::string training = training_dir(dir);
  if (!load_skin_model(a.skin_model, in.skin)) {
    if (fs::is_directory(training)) {
      std::printf("training the skin model on %s\n", training.c_str());
      in.skin = train_skin_model(training);
      save_skin_model(a.skin_model, in.skin);
    } else {
      std::printf("no training sequence beside '%s': the generic skin model\n", dir.c_str());
      in.skin = SkinModel::generic();
    }
  }
  in.source = std::move(replay);
  return in;
#else
  (void)a;
  (void)dir;
  throw Error("this build replays no STB data (libmatio was not found)");
#endif
}

Input open_input(const MainJobOptions& a) {
  if (a.input == "synth") return open_synth(a);
  if (a.input.rfind("stb:", 0) == 0) return open_stb(a, a.input.substr(4));
  throw Error("--input must be synth or stb:DIR; got '" + a.input + "'");
}

}  // namespace

void run_main_job(const MainJobOptions& a) {
  Input in = open_input(a);
  track::TrackerConfig config;
  if (a.tracker == "pso") config = config.as_pso();
  StereoConfig stereo_config = hand_stereo_config(in.rig, -1, 0, a.threads, aggregation_named(a.aggregation));
  stereo_config.semi_global.edge_step = a.edge_step;
  const StereoKind kind = a.stereo == "traditional" ? StereoKind::traditional : StereoKind::constrained;
  HandPipeline pipeline(in.rig, stereo_config, kind, in.skin, config, in.side, a.pulls);
  StatusLine status(stdout, in.frames, isatty(STDOUT_FILENO));
  OverlayPng overlay(a.overlay, a.overlay_frame < 0 ? in.frames - 1 : a.overlay_frame, in.rig, in.side);
  PoseSink* const sinks[] = {&status, &overlay};
  run_frames(*in.source, pipeline, in.frames, sinks);
}

}  // namespace sh::app

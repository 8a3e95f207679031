// The main job: skin-model training, then hand tracking frame by frame, on a live
// synthetic scene (default) or replayed STB-layout data.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

#include <unistd.h>

#include "app/commands.hpp"
#include "app/synth_args.hpp"
#include "core/error.hpp"
#include "image/draw.hpp"
#include "image/png_io.hpp"
#include "pipeline/hand_pipeline.hpp"
#include "synth/synth_source.hpp"
#ifdef STEREOHAND_HAVE_STB
#include "input/stb.hpp"
#endif

namespace sh::app {
namespace {

namespace fs = std::filesystem;

const char* state_name(track::TrackState s) {
  switch (s) {
    case track::TrackState::tracking: return "tracking";
    case track::TrackState::lost: return "lost";
    case track::TrackState::searching: break;
  }
  return "searching";
}

struct JointError {
  float mean = 0, max = 0;  // mm over the 21 joints
};

JointError joint_error(const HandJoints& a, const HandJoints& b) {
  JointError e;
  for (int j = 0; j < track::kJoints; ++j) {
    const float d = std::hypot(a[j][0] - b[j][0], a[j][1] - b[j][1], a[j][2] - b[j][2]);
    e.mean += d / track::kJoints, e.max = std::max(e.max, d);
  }
  return e;
}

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

// The model's spheres (green) and the skeleton (yellow; GT in red where known) over the
// left image.
ImageU8 overlay(const ImageU8& left, const track::TrackResult& r, track::Handedness side, const StereoRig& rig,
                const HandJoints* truth) {
  ImageU8 out = left;
  auto project = [&](float x, float y, float z, float& u, float& v) {
    u = rig.fx * x / z + rig.cx, v = rig.fy * y / z + rig.cy;
  };
  const track::SphereSet spheres = track::pose_model(r.pose, {r.scale, side});
  for (int s = 0; s < track::kSpheres; ++s) {
    if (spheres.z[s] <= 1) continue;
    float u, v;
    project(spheres.x[s], spheres.y[s], spheres.z[s], u, v);
    draw_circle(out, u, v, rig.fx * spheres.r[s] / spheres.z[s], {60, 220, 60});
  }
  auto skeleton = [&](const HandJoints& j, const Rgb& colour) {
    for (int f = 0; f < 5; ++f)
      for (int k = 0; k < 4; ++k) {
        const auto& a = j[k == 0 ? 0 : 1 + 4 * f + k - 1];
        const auto& b = j[1 + 4 * f + k];
        if (a[2] <= 1 || b[2] <= 1) continue;
        float ua, va, ub, vb;
        project(a[0], a[1], a[2], ua, va);
        project(b[0], b[1], b[2], ub, vb);
        draw_line(out, ua, va, ub, vb, colour);
      }
  };
  if (truth) skeleton(*truth, {230, 40, 40});
  skeleton(r.smoothed, {250, 230, 40});
  return out;
}

}  // namespace

void add_run(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "The main job: train the skin model, then track the hand frame by frame");
  struct Args {
    std::string input = "synth", tracker = "icppso", stereo = "constrained", overlay = "stereohand-run.png";
    std::string skin_model;
    int training_frames = 60, overlay_frame = -1, threads = 2;
    SynthArgs synth;
    ConstrainedConfig pulls;
    std::string aggregation = kHandAggregation;
    int edge_step = SemiGlobalConfig{}.edge_step;
  };
  auto a = std::make_shared<Args>();
  a->synth.backgrounds = "B2";
  a->synth.frames = 90;
  a->synth.add(*cmd);
  cmd->add_option("--input", a->input, "synth (a live synthetic scene, in memory) or stb:ROOT/images/SEQ")
      ->capture_default_str();
  cmd->add_option("--training-frames", a->training_frames, "Frames of the skin-model training phase (synth input)")
      ->capture_default_str();
  cmd->add_option("--tracker", a->tracker, "icppso or pso")
      ->check(CLI::IsMember({"icppso", "pso"}))
      ->capture_default_str();
  cmd->add_option("--stereo", a->stereo, "constrained or traditional")
      ->check(CLI::IsMember({"constrained", "traditional"}))
      ->capture_default_str();
  add_pull_options(*cmd, a->pulls);
  add_aggregation_option(*cmd, a->aggregation);
  add_edge_step_option(*cmd, a->edge_step);
  cmd->add_option("--overlay", a->overlay, "PNG of the model drawn over the left image")->capture_default_str();
  cmd->add_option("--overlay-frame", a->overlay_frame, "Frame drawn (-1: the last)")->capture_default_str();
  cmd->add_option("--threads", a->threads, "Stereo worker threads")->capture_default_str();
  cmd->add_option("--skin-model", a->skin_model,
                  "Skin model file: used instead of the training phase when it loads, written after training");
  cmd->callback([a] {
    std::unique_ptr<StereoSource> source;
    SkinModel skin;
    StereoRig rig;
    int frames = 0;
    track::Handedness side = track::Handedness::left;
    if (a->input == "synth") {
      const std::vector<synth::Background> backgrounds = a->synth.background_list();
      if (backgrounds.size() != 1) throw Error("--background: run takes one background");
      synth::SynthOptions o = a->synth.base();
      o.background = backgrounds[0];
      o.motion = a->synth.motion_list().front();
      if (a->training_frames < 2) throw Error("--training-frames must be at least 2");
      o.training_frames = a->training_frames;
      o.validate();
      check_overlay_frame(a->overlay_frame, o.frames);
      if (!load_skin_model(a->skin_model, skin)) {
        synth::SynthSource training(o.training());
        std::printf("training the skin model on %d frames of %s\n", a->training_frames,
                    o.training().sequence_name().c_str());
        skin = train_skin_model(training, a->training_frames, "the training phase", nullptr);
        save_skin_model(a->skin_model, skin);
      }
      source = std::make_unique<synth::SynthSource>(o);
      rig = o.rig, frames = o.frames;
      side = o.side == synth::Handedness::left ? track::Handedness::left : track::Handedness::right;
    } else if (a->input.rfind("stb:", 0) == 0) {
#ifdef STEREOHAND_HAVE_STB
      const std::string dir = a->input.substr(4);
      auto replay = std::make_unique<StbReplay>(dir);
      rig = replay->rig();
      frames = std::min(replay->frames(), a->synth.frames);
      check_overlay_frame(a->overlay_frame, frames);
      const std::string training = training_dir(dir);
      if (!load_skin_model(a->skin_model, skin)) {
        if (fs::is_directory(training)) {
          std::printf("training the skin model on %s\n", training.c_str());
          skin = train_skin_model(training, nullptr);
          save_skin_model(a->skin_model, skin);
        } else {
          std::printf("no training sequence beside '%s': the generic skin model\n", dir.c_str());
          skin = SkinModel::generic();
        }
      }
      source = std::move(replay);
#else
      throw Error("this build replays no STB data (libmatio was not found)");
#endif
    } else {
      throw Error("--input must be synth or stb:DIR; got '" + a->input + "'");
    }
    track::TrackerConfig config;
    if (a->tracker == "pso") config = config.as_pso();
    StereoConfig stereo_config = hand_stereo_config(rig, -1, 0, a->threads, aggregation_named(a->aggregation));
    stereo_config.semi_global.edge_step = a->edge_step;
    HandPipeline pipeline(rig, stereo_config,
                          a->stereo == "traditional" ? StereoKind::traditional : StereoKind::constrained, skin, config,
                          side, a->pulls);
    const int shown = a->overlay_frame < 0 ? frames - 1 : a->overlay_frame;
    const bool tty = isatty(STDOUT_FILENO);
    double seconds = 0, error_sum = 0, matched = 0, searched = 0;
    int done = 0, with_truth = 0, below20 = 0, below50 = 0, tracking = 0;
    for (int n = 0; n < frames; ++n) {
      const StereoFrame* f = source->next();
      if (!f) break;
      matched += pipeline.stereo_region().area() / Rect::whole(rig.width, rig.height).area();
      searched += pipeline.search_window().num_disparities;
      const auto t0 = std::chrono::steady_clock::now();
      const track::TrackResult& r = pipeline.process(f->left, f->right);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ++done;
      tracking += r.state == track::TrackState::tracking;
      float error = -1;
      if (f->has_joints) {
        const JointError e = joint_error(r.smoothed, f->joints);
        error = e.mean;
        error_sum += e.mean, ++with_truth, below20 += e.max < 20, below50 += e.max < 50;
      }
      if (n == shown) {
        write_png(a->overlay, overlay(f->left, r, side, rig, f->has_joints ? &f->joints : nullptr));
      }
      if (tty || n % 30 == 29 || n + 1 == frames) {
        std::printf("%sframe %4d/%d  %5.1f fps  %-9s  confidence %.2f", tty ? "\r" : "", n + 1, frames, done / seconds,
                    state_name(r.state), r.confidence);
        if (error >= 0) std::printf("  error %6.1f mm", error);
        std::printf(tty ? "   " : "\n");
        std::fflush(stdout);
      }
    }
    if (tty) std::printf("\n");
    std::printf("%d frames, %.1f frames/s (%.0f ms per frame), tracking in %.0f %% of them\n", done, done / seconds,
                1000 * seconds / done, 100.0 * tracking / done);
    std::printf("the stereo matched %.0f %% of the image (the hand's region) and %.0f disparities on average\n",
                100.0 * matched / done, searched / done);
    if (with_truth)
      std::printf(
          "against the ground truth: mean joint error %.1f mm; max joint error < 20 mm in %.0f %%, < 50 mm in "
          "%.0f %% of the frames\n",
          error_sum / with_truth, 100.0 * below20 / with_truth, 100.0 * below50 / with_truth);
    std::printf("overlay of frame %d: %s\n", shown, a->overlay.c_str());
  });
}

}  // namespace sh::app

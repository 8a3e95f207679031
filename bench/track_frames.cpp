// Runs STEPS tracking steps (or whole pipeline frames) on one synthetic frame (B2 Counting,
// STB rig, 640x480), single-threaded, for instruction counts under qemu-insn: count N and
// N + K steps and divide the difference by K, so that set-up and rendering cancel.
//   icppso, pso: a tracking step from the frame's true pose, GT mask and rendered depth;
//     pso gets as many generations as ICPPSO spends cost evaluations (as in bench_track).
//   search: a frame with no previous pose (the from-scratch search, size fit included).
//   pipeline: HandPipeline::process with the generic skin model and constrained stereo
//     over the app's hand range, tracking on from the previous frame's pose;
//     pipeline-guided: the same with the paper's guided filter in every pass.
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "pipeline/hand_pipeline.hpp"
#include "stereo/hand_stereo.hpp"
#include "synth/synth_source.hpp"

using namespace sh;

// One stereo thread: the instruction counter is not atomic.
constexpr int kThreads = 1;

int main(int argc, char** argv) {
  const std::string mode = argc == 3 ? argv[1] : "";
  const int steps = argc == 3 ? std::atoi(argv[2]) : 0;
  if (steps < 1 ||
      (mode != "icppso" && mode != "pso" && mode != "search" && mode != "pipeline" && mode != "pipeline-guided")) {
    std::fprintf(stderr, "usage: track_frames icppso|pso|search|pipeline|pipeline-guided STEPS\n");
    return 2;
  }
  synth::SynthOptions options;
  options.background = synth::Background::b2;
  options.frames = 1;
  synth::SynthSource source(options);
  const StereoFrame& f = *source.next();
  const StereoRig& rig = options.rig;
  track::TrackerConfig config;
  if (mode == "pso") {
    config.kind = track::TrackerKind::pso;
    config.generations *= 1 + config.icp_steps;
  }

  double cost = 0;
  long evaluations = 0;
  int tracking = 0;
  auto tally = [&](const track::TrackResult& r) {
    cost += r.cost;
    evaluations += r.cost_evaluations;
    tracking += r.state == track::TrackState::tracking;
  };
  if (mode == "pipeline" || mode == "pipeline-guided") {
    const Aggregation aggregation = mode == "pipeline" ? Aggregation::semiglobal : Aggregation::guided;
    HandPipeline pipeline(rig, hand_stereo_config(rig, -1, 0, kThreads, aggregation), StereoKind::constrained,
                          SkinModel::generic(), config);
    // Every frame, the first included, tracks: the search is measured on its own.
    pipeline.tracker().start_from(f.pose, f.hand_scale);
    for (int s = 0; s < steps; ++s) tally(pipeline.process(f.left, f.right));
  } else {
    ImageF32 depth(f.depth_mm.width, f.depth_mm.height);
    for (std::size_t i = 0; i < depth.pixels.size(); ++i) depth.pixels[i] = f.depth_mm.pixels[i];
    track::Tracker tracker(HandPipeline::camera(rig), config);
    for (int s = 0; s < steps; ++s) {
      if (mode == "search")
        tracker.reset();
      else
        tracker.start_from(f.pose, f.hand_scale);
      tally(tracker.track(f.mask, depth));
    }
  }
  std::printf("%s steps=%d cost_evaluations/step=%.1f tracking=%d/%d mean_cost=%.4f\n", mode.c_str(), steps,
              static_cast<double>(evaluations) / steps, tracking, steps, cost / steps);
  return 0;
}

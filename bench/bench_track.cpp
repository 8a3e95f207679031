// One tracking step on a synthetic 640x480 frame (GT mask and active depth), one core:
// ICPPSO with the default budget, and PSO at the same number of cost evaluations.
// The goal: at most 10 ms per ICPPSO step on this machine.
#include <benchmark/benchmark.h>

#include "synth/synth_source.hpp"
#include "track/tracker.hpp"

namespace {

using namespace sh::track;

struct Frame {
  sh::synth::SynthOptions options;
  sh::synth::RenderedFrame rendered;
  sh::ImageF32 depth;
  Pose pose{};
  float scale = 1;
  Frame() {
    options.background = sh::synth::Background::b2;
    options.frames = 1;
    const sh::synth::SynthSequence sequence(options);
    sh::synth::Renderer renderer(options.rig, options.render);
    rendered = sh::synth::make_rendered_frame(options.rig);
    const sh::synth::SynthTruth t = sequence.render(0, renderer, rendered);
    depth = sh::ImageF32(options.rig.width, options.rig.height);
    for (std::size_t i = 0; i < depth.pixels.size(); ++i) depth.pixels[i] = rendered.depth_mm.pixels[i];
    std::copy(t.pose.begin(), t.pose.end(), pose.begin());
    scale = t.hand_scale;
  }
  CameraModel camera() const {
    const sh::StereoRig& r = options.rig;
    return {r.width, r.height, r.fx, r.fy, r.cx, r.cy};
  }
};

const Frame& frame() {
  static const Frame f;
  return f;
}

void step(benchmark::State& state, const TrackerConfig& config) {
  const Frame& f = frame();
  Tracker tracker(f.camera(), config);
  long evaluations = 0;
  for (auto _ : state) {
    tracker.start_from(f.pose, f.scale);
    const TrackResult& r = tracker.track(f.rendered.mask, f.depth);
    evaluations = r.cost_evaluations;
    benchmark::DoNotOptimize(r.cost);
  }
  state.counters["cost_evaluations"] = static_cast<double>(evaluations);
}

void BM_TrackIcpPso(benchmark::State& state) {
  step(state, TrackerConfig{});
}
BENCHMARK(BM_TrackIcpPso)->Unit(benchmark::kMillisecond);

void BM_TrackPsoSameEvaluations(benchmark::State& state) {
  TrackerConfig c;
  c.kind = TrackerKind::pso;
  c.generations = c.generations * (1 + c.icp_steps);
  step(state, c);
}
BENCHMARK(BM_TrackPsoSameEvaluations)->Unit(benchmark::kMillisecond);

// The parts: observation (sub-sampling, distance transforms, palm) and one cost.
void BM_TrackObservation(benchmark::State& state) {
  const Frame& f = frame();
  Observation obs(f.camera());
  for (auto _ : state) {
    obs.set(f.rendered.mask, f.depth);
    benchmark::DoNotOptimize(obs.size());
  }
}
BENCHMARK(BM_TrackObservation)->Unit(benchmark::kMicrosecond);

// One cost evaluation (argument 0) or one linearisation for Gauss-Newton (argument 1).
void BM_TrackCost(benchmark::State& state) {
  const Frame& f = frame();
  Observation obs(f.camera());
  obs.set(f.rendered.mask, f.depth);
  Cost cost(256);
  Matrix26 h;
  Vector26 g;
  const HandShape shape{f.scale, Handedness::left};
  for (auto _ : state)
    benchmark::DoNotOptimize(state.range(0) ? cost.linearise(obs, f.pose, shape, h, g).total
                                            : cost.evaluate(obs, f.pose, shape).total);
}
BENCHMARK(BM_TrackCost)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

// Synthetic stereo hand frames: a 640x480 pair + active depth + GT mask per iteration,
// one core. The bar: at most 100 ms per frame on this machine.
#include <benchmark/benchmark.h>

#include "synth/synth_source.hpp"

namespace {

using namespace sh::synth;

void BM_SynthFrame(benchmark::State& state) {
  SynthOptions o;
  o.background = static_cast<Background>(state.range(0));
  o.motion = state.range(1) ? Motion::random : Motion::counting;
  const SynthSequence sequence(o);
  Renderer renderer(o.rig, o.render);
  RenderedFrame frame = make_rendered_frame(o.rig);
  int i = 0;
  for (auto _ : state) {
    sequence.render(i, renderer, frame);
    i = (i + 7) % o.frames;
    benchmark::DoNotOptimize(frame.left.pixels.data());
  }
  state.SetLabel(o.sequence_name());
}
BENCHMARK(BM_SynthFrame)->ArgsProduct({{1, 2, 3, 4, 5, 6}, {0, 1}})->Unit(benchmark::kMillisecond)->MinTime(1.0);

// Scene set-up (textures) per sequence.
void BM_SynthSequenceSetup(benchmark::State& state) {
  SynthOptions o;
  o.background = static_cast<Background>(state.range(0));
  for (auto _ : state) {
    const SynthSequence sequence(o);
    benchmark::DoNotOptimize(&sequence);
  }
}
BENCHMARK(BM_SynthSequenceSetup)->DenseRange(1, 6)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// The segmentation stage at 640x480, 128 disparities: skin lookup, constrained stereo
// (traditional pass + skin-guided pass + colour-guided pass) and the hand mask, on a
// synthetic B1 frame; and each part alone, to show where the time goes. Also the
// background model that gives the skin training its foreground, both kernel twins; and
// the semi-global alternative to the traditional pass.
#include <benchmark/benchmark.h>

#include "background_bench.hpp"
#include "pipeline/hand_pipeline.hpp"
#include "segment/hand_segmenter.hpp"
#include "skin/skin_model.hpp"
#include "stereo/constrained_stereo.hpp"
#include "synth/synth_source.hpp"

namespace {

struct Frame {
  sh::synth::SynthSource source{[] {
    sh::synth::SynthOptions o;
    o.frames = 1;
    return o;
  }()};
  const sh::StereoFrame* f = source.next();
};

const Frame& frame() {
  static const Frame instance;
  return instance;
}

// aggregation 1: the semi-global aggregation where it can replace the guided filter.
sh::StereoConfig config(int threads, int aggregation = 0) {
  sh::StereoConfig c;
  c.aggregation = aggregation ? sh::Aggregation::semiglobal : sh::Aggregation::guided;
  c.width = 640;
  c.height = 480;
  // Hands at about 410-880 mm.
  c.min_disparity = 112;
  c.num_disparities = 128;
  c.threads = threads;
  return c;
}

void report(benchmark::State& state) {
  state.counters["Mde/s"] = benchmark::Counter(640.0 * 480 * 128, benchmark::Counter::kIsIterationInvariantRate);
}

// edge_step: the colour edges of the semi-global last pass (16, the default, or 0: none).
void BM_SegmentationStage(benchmark::State& state) {
  const sh::StereoFrame& f = *frame().f;
  const sh::SkinModel skin = sh::SkinModel::generic();
  sh::StereoConfig c = config(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  c.semi_global.edge_step = static_cast<int>(state.range(2));
  sh::ConstrainedStereo stereo(c);
  sh::HandSegmenter segmenter(640, 480, 822.79f * 120.054f);
  sh::ImageU8 p_skin(640, 480);
  for (auto _ : state) {
    skin.lookup(f.left, p_skin);
    const sh::ImageF32& disparity = stereo.compute(f.left, f.right, p_skin);
    benchmark::DoNotOptimize(segmenter.segment(p_skin, disparity, &stereo.unsupported()).pixels.data());
  }
  report(state);
}
BENCHMARK(BM_SegmentationStage)
    ->ArgNames({"threads", "semiglobal", "edge_step"})
    ->ArgsProduct({{1, 2}, {0}, {0}})
    ->ArgsProduct({{1, 2}, {1}, {0, 16}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The run loop's frame as the app configures it (hands 280 mm - 1 m: 96 + 256
// disparities): skin, constrained stereo on the hand's region and disparity window, hand
// mask, depth and one ICPPSO tracking step.
void BM_WholeFrame(benchmark::State& state) {
  const sh::StereoFrame& f = *frame().f;
  sh::StereoConfig c = config(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  c.min_disparity = 96;
  c.num_disparities = 256;
  const sh::synth::SynthOptions o;
  sh::HandPipeline pipeline(o.rig, c, sh::StereoKind::constrained, sh::SkinModel::generic(), {});
  sh::track::Pose pose;
  std::copy(f.pose.begin(), f.pose.end(), pose.begin());
  pipeline.tracker().start_from(pose, f.hand_scale);
  pipeline.process(f.left, f.right);  // the first frame matches the whole image, the rest the hand's region
  double matched = 0, searched = 0;
  for (auto _ : state) {
    matched += pipeline.stereo_region().area() / sh::Rect::whole(640, 480).area();
    searched += pipeline.search_window().num_disparities;
    benchmark::DoNotOptimize(pipeline.process(f.left, f.right).cost);
  }
  state.counters["fps"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  // The mean share of the image matched (B1's generic-model mask takes in background at
  // times, and a hand that reaches the region's edge gives the whole image).
  state.counters["region%"] = benchmark::Counter(100.0 * matched, benchmark::Counter::kAvgIterations);
  state.counters["disparities"] = benchmark::Counter(searched, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_WholeFrame)
    ->ArgNames({"threads", "semiglobal"})
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_TraditionalPassOnly(benchmark::State& state) {
  const sh::StereoFrame& f = *frame().f;
  sh::TraditionalStereo stereo(config(static_cast<int>(state.range(0))));
  for (auto _ : state) benchmark::DoNotOptimize(stereo.compute(f.left, f.right).disparity.pixels.data());
  report(state);
}
BENCHMARK(BM_TraditionalPassOnly)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The traditional pass with semi-global aggregation in place of the guided filter (not
// the paper's): the whole image (0) or a near hand's 240x240 region (1), on 1 or 2 threads.
void BM_SemiGlobalPassOnly(benchmark::State& state) {
  const sh::StereoFrame& f = *frame().f;
  sh::TraditionalStereo stereo(config(static_cast<int>(state.range(1)), 1));
  const sh::Rect region = state.range(0) ? sh::Rect{200, 120, 440, 360} : sh::Rect::whole(640, 480);
  stereo.set_region(region);
  for (auto _ : state) benchmark::DoNotOptimize(stereo.compute(f.left, f.right).disparity.pixels.data());
  state.counters["Mde/s"] = benchmark::Counter(region.area() * 128, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SemiGlobalPassOnly)
    ->ArgNames({"region", "threads"})
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_SkinLookup(benchmark::State& state) {
  const sh::StereoFrame& f = *frame().f;
  const sh::SkinModel skin = sh::SkinModel::generic();
  sh::ImageU8 p_skin(640, 480);
  for (auto _ : state) {
    skin.lookup(f.left, p_skin);
    benchmark::DoNotOptimize(p_skin.pixels.data());
  }
}
BENCHMARK(BM_SkinLookup)->Unit(benchmark::kMillisecond);

void BM_HandMask(benchmark::State& state) {
  const sh::StereoFrame& f = *frame().f;
  const sh::SkinModel skin = sh::SkinModel::generic();
  sh::ImageU8 p_skin(640, 480);
  skin.lookup(f.left, p_skin);
  sh::HandSegmenter segmenter(640, 480, 822.79f * 120.054f);
  for (auto _ : state) {
    segmenter.reset();  // the start search each time: the dearer case
    benchmark::DoNotOptimize(segmenter.segment(p_skin, f.disparity).pixels.data());
  }
}
BENCHMARK(BM_HandMask)->Unit(benchmark::kMillisecond);

// The background model (skin training's foreground), NEON kernel and scalar twin.
void BM_BackgroundGmm(benchmark::State& state, sh::bench::BackgroundBench::Update update) {
  sh::bench::BackgroundBench bench(update, 16);
  for (auto _ : state) {
    bench.frame();
    benchmark::DoNotOptimize(bench.foreground().data());
  }
}
BENCHMARK_CAPTURE(BM_BackgroundGmm, neon, sh::simd::gmm_update_neon)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BackgroundGmm, scalar, sh::simd::gmm_update_scalar)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

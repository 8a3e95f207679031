// Rectification of a raw stereo pair (both cameras' remaps) per frame on one core: RGB
// and grey, 640x480 and 1280x720.
#include <benchmark/benchmark.h>

#include "rectify_bench.hpp"

namespace {

void BM_RectifyPair(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0)), height = static_cast<int>(state.range(1));
  const int channels = static_cast<int>(state.range(2));
  const sh::Rectifier rectifier(sh::bench::generated_calibration(width, height), width, height);
  const sh::ImageU8 left_raw = sh::bench::textured_image(width, height, channels);
  const sh::ImageU8 right_raw = sh::bench::textured_image(width, height, channels);
  sh::ImageU8 left, right;
  for (auto _ : state) {
    rectifier.rectify(left_raw, right_raw, left, right);
    benchmark::DoNotOptimize(left.pixels.data());
    benchmark::DoNotOptimize(right.pixels.data());
  }
}

BENCHMARK(BM_RectifyPair)
    ->ArgNames({"w", "h", "channels"})
    ->Args({640, 480, 3})
    ->Args({1280, 720, 3})
    ->Args({640, 480, 1})
    ->Args({1280, 720, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// A camera frame's conversion, YUYV to RGB, on one core: one 1280x720 view and a whole
// 2560x720 side-by-side frame, the NEON kernel (SIMDe on x86) against its scalar twin.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "simd/colour.hpp"

namespace {

template <void (*Convert)(const uint8_t*, int, uint8_t*)>
void BM_YuyvToRgb(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0)), height = static_cast<int>(state.range(1));
  std::vector<uint8_t> yuyv(std::size_t(width) * height * 2), rgb(std::size_t(width) * height * 3);
  for (std::size_t i = 0; i < yuyv.size(); ++i) yuyv[i] = static_cast<uint8_t>(i * 37 + i / 2048);
  for (auto _ : state) {
    for (int y = 0; y < height; ++y)
      Convert(yuyv.data() + std::size_t(y) * width * 2, width, rgb.data() + std::size_t(y) * width * 3);
    benchmark::DoNotOptimize(rgb.data());
  }
}

BENCHMARK_TEMPLATE(BM_YuyvToRgb, sh::simd::yuyv_to_rgb_neon)
    ->Args({1280, 720})
    ->Args({2560, 720})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_YuyvToRgb, sh::simd::yuyv_to_rgb_scalar)->Args({1280, 720})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

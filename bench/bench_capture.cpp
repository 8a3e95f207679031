// A camera frame's conversion to RGB on one core. YUYV: one 1280x720 view and a whole
// 2560x720 side-by-side frame, the NEON kernel (SIMDe on x86) against its scalar twin.
// MJPEG: a 2560x720 side-by-side frame through our decoder (capture_bench.hpp); the
// counter jpeg_bytes is the frame's size.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "capture_bench.hpp"
#include "platform/mjpeg_decoder.hpp"
#include "simd/colour.hpp"

namespace {

template <void (*Convert)(const uint8_t*, int, uint8_t*)>
void BM_YuyvToRgb(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0)), height = static_cast<int>(state.range(1));
  const std::vector<uint8_t> yuyv = sh::bench::yuyv_pattern(width, height);
  std::vector<uint8_t> rgb(std::size_t(width) * height * 3);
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

void BM_MjpegDecode(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0)), height = static_cast<int>(state.range(1));
  const std::vector<uint8_t> jpeg = sh::bench::uvc_jpeg(sh::bench::side_by_side_scene(width, height));
  sh::platform::MjpegDecoder decoder;
  sh::ImageU8 rgb(width, height, 3);
  for (auto _ : state) {
    if (!decoder.decode(jpeg.data(), jpeg.size(), rgb)) state.SkipWithError(decoder.error().c_str());
    benchmark::DoNotOptimize(rgb.pixels.data());
  }
  state.counters["jpeg_bytes"] = static_cast<double>(jpeg.size());
}

BENCHMARK(BM_MjpegDecode)->Args({2560, 720})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

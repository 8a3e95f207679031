// Speed of the stereo core on the real 640x480 STB pair, in Mde/s (million pixel-
// disparities per second), one thread and all threads; OpenCV's block matchers as peers.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <thread>

#include "image/convert.hpp"
#include "image/png_io.hpp"
#include "stereo/stereo.hpp"

#ifdef STEREOHAND_OPENCV_PEER
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#endif

namespace {

constexpr int kMinDisparity = 96;  // STB hands sit at 100-400 px

struct Pair {
  sh::ImageU8 left, right, left_grey, right_grey;
  Pair() {
    const std::string dir = std::string(STEREOHAND_DATA_DIR) + "/stb/images/B1Counting/";
    left = sh::read_png_rgb(dir + "BB_left_0.png");
    right = sh::read_png_rgb(dir + "BB_right_0.png");
    left_grey = right_grey = sh::ImageU8(left.width, left.height, 1);
    sh::to_grey(left, left_grey);
    sh::to_grey(right, right_grey);
  }
};

const Pair& pair() {
  static const Pair p;
  return p;
}

int all_threads() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

sh::StereoConfig config(int num, int threads, sh::GuideKind guide) {
  sh::StereoConfig c;
  c.width = pair().left.width;
  c.height = pair().left.height;
  c.min_disparity = kMinDisparity;
  c.num_disparities = num;
  c.threads = threads;
  c.guide = guide;
  return c;
}

void report(benchmark::State& state, double pixel_disparities) {
  state.counters["Mde/s"] = benchmark::Counter(pixel_disparities / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}

double frame_de(int num) {
  return double(pair().left.width) * pair().left.height * num;
}

void BM_Census(benchmark::State& state) {
  const auto& p = pair();
  sh::ThreadPool pool(static_cast<int>(state.range(0)));
  sh::CensusCost census(p.left.width, p.left.height, {9, 7}, kMinDisparity, 64, kMinDisparity + 64, 1);
  for (auto _ : state) census.compute(p.left_grey, p.right_grey, pool);
  state.counters["Mpx/s"] =
      benchmark::Counter(2.0 * p.left.width * p.left.height / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Census)->ArgName("threads")->Arg(1)->Arg(all_threads())->Unit(benchmark::kMillisecond)->UseRealTime();

// Every cost row of the frame, rows spread over the threads.
void BM_Cost(benchmark::State& state) {
  const auto& p = pair();
  const int num = static_cast<int>(state.range(0));
  sh::ThreadPool pool(static_cast<int>(state.range(1)));
  sh::CensusCost census(p.left.width, p.left.height, {9, 7}, kMinDisparity, num, kMinDisparity + num, 1);
  census.compute(p.left_grey, p.right_grey, pool);
  std::vector<std::vector<uint16_t>> rows(pool.size(),
                                          std::vector<uint16_t>(static_cast<std::size_t>(p.left.width) * num));
  auto band = [&](int b, int w) {
    for (int y = p.left.height * b / pool.size(); y < p.left.height * (b + 1) / pool.size(); ++y) {
      census.row(y, 0, 1, p.left.width, rows[w].data());
      benchmark::DoNotOptimize(rows[w].data());
    }
  };
  for (auto _ : state) pool.run(pool.size(), band);
  report(state, frame_de(num));
}
BENCHMARK(BM_Cost)
    ->ArgNames({"disp", "threads"})
    ->Args({64, 1})
    ->Args({64, all_threads()})
    ->Args({128, 1})
    ->Args({128, all_threads()})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

class NullSink final : public sh::AggregatedRowSink {
 public:
  void consume(int, int, int, const float* q) override { benchmark::DoNotOptimize(q); }
};

void BM_Aggregation(benchmark::State& state) {
  const auto& p = pair();
  const int num = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  const bool rgb = state.range(2) != 0;
  const auto c = config(num, threads, rgb ? sh::GuideKind::rgb : sh::GuideKind::grey);
  sh::CensusCost census(c.width, c.height, c.census, c.min_disparity, num, c.min_disparity + num, 1);
  sh::ThreadPool pool(1);
  census.compute(p.left_grey, p.right_grey, pool);
  sh::GuideStatistics guide(c.width, c.height, rgb ? 3 : 1, c.radius, c.eps, 1);
  guide.compute(rgb ? p.left : p.left_grey);
  sh::GuidedAggregation aggregation({c.width, c.height, num, c.radius, rgb ? 3 : 1, threads, c.cache_budget, 1, {}});
  NullSink sink;
  for (auto _ : state) aggregation.run(census, guide, sink);
  report(state, frame_de(num));
}

// The default pipeline: the fast guided filter (subsample 2).
void BM_TraditionalStereo(benchmark::State& state) {
  const auto& p = pair();
  const int num = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  const bool rgb = state.range(2) != 0;
  sh::TraditionalStereo stereo(config(num, threads, rgb ? sh::GuideKind::rgb : sh::GuideKind::grey));
  for (auto _ : state) stereo.compute(p.left, p.right);
  report(state, frame_de(num));
}

// The exact guided filter (subsample 1) with its own tuning (radius 9, eps 0.0003).
void BM_TraditionalStereoExact(benchmark::State& state) {
  const auto& p = pair();
  const int num = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  auto c = config(num, threads, state.range(2) != 0 ? sh::GuideKind::rgb : sh::GuideKind::grey);
  c.subsample = 1;
  c.radius = 9;
  c.eps = 0.0003f;
  sh::TraditionalStereo stereo(c);
  for (auto _ : state) stereo.compute(p.left, p.right);
  report(state, frame_de(num));
}

void stereo_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"disp", "threads", "rgb"});
  for (int rgb : {0, 1})
    for (int num : {64, 128})
      for (int threads : {1, all_threads()}) b->Args({num, threads, rgb});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}
BENCHMARK(BM_Aggregation)->Apply(stereo_args);
BENCHMARK(BM_TraditionalStereo)->Apply(stereo_args);
BENCHMARK(BM_TraditionalStereoExact)->Apply(stereo_args);

#ifdef STEREOHAND_OPENCV_PEER
cv::Mat as_mat(const sh::ImageU8& g) {
  return cv::Mat(g.height, g.width, CV_8UC1, const_cast<uint8_t*>(g.pixels.data()));
}

void BM_OpenCV_StereoBM(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto& p = pair();
  auto bm = cv::StereoBM::create(64, 15);
  bm->setMinDisparity(kMinDisparity);
  cv::Mat out;
  for (auto _ : state) bm->compute(as_mat(p.left_grey), as_mat(p.right_grey), out);
  report(state, frame_de(64));
}
BENCHMARK(BM_OpenCV_StereoBM)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_OpenCV_SGBM_3WAY(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto& p = pair();
  auto sgbm =
      cv::StereoSGBM::create(kMinDisparity, 64, 5, 8 * 25, 32 * 25, 1, 63, 10, 100, 2, cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat out;
  for (auto _ : state) sgbm->compute(as_mat(p.left_grey), as_mat(p.right_grey), out);
  report(state, frame_de(64));
}
BENCHMARK(BM_OpenCV_SGBM_3WAY)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

// Keeps each run's real time per iteration so main can print our ratio to the peers.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) seconds[r.benchmark_name()] = r.GetAdjustedRealTime() / 1e3;
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> seconds;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto& s = reporter.seconds;
  for (const char* ours_name : {"BM_TraditionalStereo", "BM_TraditionalStereoExact"}) {
    const auto ours = s.find(std::string(ours_name) + "/disp:64/threads:1/rgb:0/real_time");
    for (const char* peer : {"BM_OpenCV_SGBM_3WAY/real_time", "BM_OpenCV_StereoBM/real_time"}) {
      const auto it = s.find(peer);
      if (ours != s.end() && it != s.end())
        std::printf("%s (grey guide, 64 disparities, 1 thread) vs %s: %.2fx the speed\n", ours_name, peer,
                    it->second / ours->second);
    }
  }
  benchmark::Shutdown();
  return 0;
}

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <utility>
#include <vector>

#include "expect_error.hpp"
#include "stereo/constrained_stereo.hpp"
#include "stereo/semi_global.hpp"
#include "stereo/stereo.hpp"

namespace {

// Random costs below `limit`, held whole.
class RandomCost final : public sh::CostSource {
 public:
  RandomCost(int w, int h, int num, unsigned seed, int limit = 64)
      : w_(w), h_(h), num_(num), costs_(std::size_t(w) * h * num) {
    std::mt19937 rng(seed);
    for (auto& c : costs_) c = static_cast<std::uint16_t>(rng() % static_cast<unsigned>(limit));
  }
  int width() const override { return w_; }
  int height() const override { return h_; }
  int min_disparity() const override { return 0; }
  int num_disparities() const override { return num_; }
  void row(int y, int x0, int step, int n, std::uint16_t* out) const override {
    for (int i = 0; i < n; ++i) std::copy_n(&at(x0 + i * step, y, 0), num_, out + i * num_);
  }
  const std::uint16_t& at(int x, int y, int k) const { return costs_[(std::size_t(y) * w_ + x) * num_ + k]; }

 private:
  int w_, h_, num_;
  std::vector<std::uint16_t> costs_;
};

struct Capture final : sh::AggregatedRowSink {
  Capture(int width, int height, int disparities)
      : w(width), num(disparities), costs(std::size_t(width) * height * disparities, -1.0f) {}
  void consume(int y, int x0, int n, const float* q) override {
    std::copy_n(q, std::size_t(n) * num, costs.begin() + (std::size_t(y) * w + x0) * num);
  }
  int w, num;
  std::vector<float> costs;
};

// The recurrence written out directly over the region: each path walks from the
// region's border; the box replicates the image's border; a pixel's cost counts at most
// 128; a step between pixels whose guide colours differ by more than edge_step in a
// channel has P2 p2_edge.
std::vector<int> reference(const RandomCost& c, const sh::SemiGlobalConfig& s, const sh::Rect& r,
                           const sh::ImageU8& guide) {
  const int W = c.width(), H = c.height(), D = c.num_disparities(), b = s.box_radius;
  const int P1 = s.p1 * s.box_area();
  auto P2 = [&](int x, int y, int px, int py) {
    bool edge = false;
    for (int ch = 0; ch < guide.channels; ++ch)
      edge |= std::abs(guide.at(r.x0 + x, r.y0 + y, ch) - guide.at(r.x0 + px, r.y0 + py, ch)) > s.edge_step;
    return (s.edge_step > 0 && edge ? s.p2_edge : s.p2) * s.box_area();
  };
  const int rw = r.width(), rh = r.height();
  auto index = [&](int x, int y, int k) { return (std::size_t(y) * rw + x) * D + k; };
  std::vector<int> box(std::size_t(rw) * rh * D, 0), total(box.size(), 0);
  for (int y = 0; y < rh; ++y)
    for (int x = 0; x < rw; ++x)
      for (int k = 0; k < D; ++k)
        for (int dy = -b; dy <= b; ++dy)
          for (int dx = -b; dx <= b; ++dx)
            box[index(x, y, k)] +=
                std::min<int>(128, c.at(std::clamp(r.x0 + x + dx, 0, W - 1), std::clamp(r.y0 + y + dy, 0, H - 1), k));
  const int steps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (const auto& step : steps) {
    std::vector<int> L(box.size());
    const int sx = step[0], sy = step[1];
    // Visit pixels so that p - r comes first.
    for (int i = 0; i < rh; ++i)
      for (int j = 0; j < rw; ++j) {
        const int y = sy < 0 ? rh - 1 - i : i, x = sx < 0 ? rw - 1 - j : j;
        const int px = x - sx, py = y - sy;
        const bool first = px < 0 || px >= rw || py < 0 || py >= rh;
        int lowest = 1 << 30;
        const int jump = first ? 0 : P2(x, y, px, py);
        if (!first)
          for (int k = 0; k < D; ++k) lowest = std::min(lowest, L[index(px, py, k)]);
        for (int k = 0; k < D; ++k) {
          int v = box[index(x, y, k)];
          if (!first) {
            int best = std::min(L[index(px, py, k)], lowest + jump);
            if (k > 0) best = std::min(best, L[index(px, py, k - 1)] + P1);
            if (k + 1 < D) best = std::min(best, L[index(px, py, k + 1)] + P1);
            v += best - lowest;
          }
          L[index(x, y, k)] = v;
          total[index(x, y, k)] += v;
        }
      }
  }
  return total;
}

// Bit-exact on regions inside and at the image's border (also narrower than the box),
// for no box, a 5x5 and the largest (9x9), with costs above the clamp and the largest
// p2 the 16 bits allow, for a volume narrower than the one configured (a moved window)
// and for one with a scalar tail, one object reused throughout; with and without the
// lower P2 at a random colour or grey guide's edges.
void expect_the_recurrence(sh::ThreadPool& pool) {
  const int W = 37, H = 23;
  struct Case {
    int box, p2, edge_step, channels;
  };
  for (const Case& t : {Case{0, 20, 0, 3}, Case{2, 20, 0, 3}, Case{2, 16383 / 25 - 128, 0, 3},
                        Case{4, 16383 / 81 - 128, 0, 3}, Case{0, 20, 12, 3}, Case{2, 16383 / 25 - 128, 12, 1}}) {
    sh::SemiGlobalConfig s;
    s.width = W;
    s.height = H;
    s.num_disparities = 16;
    s.box_radius = t.box;
    s.p1 = 3;
    s.p2 = t.p2;
    s.edge_step = t.edge_step;
    s.p2_edge = 5;
    s.threads = pool.size();
    sh::SemiGlobalAggregation sgm(s);
    sh::ImageU8 guide(W, H, t.channels);
    std::mt19937 rng(3);
    for (auto& v : guide.pixels) v = static_cast<std::uint8_t>(100 + rng() % 20);
    for (const int D : {16, 8, 13})
      for (const sh::Rect region : {sh::Rect::whole(W, H), sh::Rect{5, 3, 30, 20}, sh::Rect{0, 9, 11, 23},
                                    sh::Rect{0, 2, 1, 10}, sh::Rect{W - 2, 0, W, 8}}) {
        const RandomCost costs(W, H, D, 7, 200);
        Capture out(W, H, D);
        sgm.run(costs, out, region, pool, &guide);
        const std::vector<int> want = reference(costs, s, region, guide);
        long wrong = 0, untouched_outside = 0, outside = 0;
        for (int y = 0; y < H; ++y)
          for (int x = 0; x < W; ++x) {
            const bool inside = x >= region.x0 && x < region.x1 && y >= region.y0 && y < region.y1;
            for (int k = 0; k < D; ++k) {
              const float got = out.costs[(std::size_t(y) * W + x) * D + k];
              if (!inside) {
                ++outside;
                untouched_outside += got == -1.0f;
                continue;
              }
              const std::size_t i = ((std::size_t(y) - region.y0) * region.width() + (x - region.x0)) * D + k;
              wrong += got != static_cast<float>(want[i]);
            }
          }
        EXPECT_EQ(wrong, 0) << "box " << t.box << " p2 " << t.p2 << " edge step " << t.edge_step << " channels "
                            << t.channels << " disparities " << D << " region " << region.x0 << "," << region.y0;
        EXPECT_EQ(untouched_outside, outside);
      }
  }
}

TEST(SemiGlobalAggregation, FollowsTheRecurrenceOnARegion) {
  sh::ThreadPool one(1);
  expect_the_recurrence(one);
}

// Bands of rows and of columns on three workers give the same sums; a pool larger than
// configured is refused.
TEST(SemiGlobalAggregation, ThreadedBandsFollowTheRecurrence) {
  sh::ThreadPool three(3);
  expect_the_recurrence(three);
  sh::SemiGlobalConfig s;
  s.width = 64;
  s.height = 48;
  s.num_disparities = 16;
  s.threads = 2;
  sh::SemiGlobalAggregation sgm(s);
  const RandomCost costs(64, 48, 16, 1);
  Capture out(64, 48, 16);
  expect_error([&] { sgm.run(costs, out, sh::Rect::whole(64, 48), three); }, "a pool of 3 threads, configured for 2");
}

TEST(SemiGlobalAggregation, BadSettingsNameTheProblem) {
  auto make = [](auto change) {
    return [change] {
      sh::SemiGlobalConfig s;
      s.width = 64;
      s.height = 48;
      change(s);
      sh::SemiGlobalAggregation sgm(s);
    };
  };
  expect_error(make([](auto& s) { s.p2 = 4; }), "p2 must be >= p1");
  expect_error(make([](auto& s) { s.p1 = -1; }), "p1");
  expect_error(make([](auto& s) { s.box_radius = 5; }), "box radius");
  expect_error(make([](auto& s) { s.p2 = 1000; }), "overflows");
  expect_error(make([](auto& s) { s.p2 = 1 << 30; }), "overflows");
  expect_error(make([](auto& s) { s.num_disparities = 300; }), "num-disp");
  const RandomCost too_big(65, 48, 16, 1);
  expect_error(
      [&] {
        sh::SemiGlobalConfig s;
        s.width = 64;
        s.height = 48;
        s.num_disparities = 16;
        sh::SemiGlobalAggregation sgm(s);
        Capture out(65, 48, 16);
        sh::ThreadPool pool(1);
        sgm.run(too_big, out, sh::Rect::whole(64, 48), pool);
      },
      "does not fit");
  expect_error(make([](auto& s) { s.threads = 0; }), "threads");
  expect_error(make([](auto& s) { s.edge_step = 256; }), "edge step");
  expect_error(make([](auto& s) {
                 s.edge_step = 8;
                 s.p2_edge = 200;
               }),
               "p2_edge (P2 at a colour edge) must lie in [p1, p2] = [8, 128], got 200");
  expect_error(make([](auto& s) {
                 s.edge_step = 8;
                 s.p2_edge = 2;
               }),
               "p2_edge");
  expect_error(
      [&] {
        sh::SemiGlobalConfig s;
        s.width = 64;
        s.height = 48;
        sh::SemiGlobalAggregation sgm(s);
        const RandomCost costs(64, 48, 16, 1);
        Capture out(64, 48, 16);
        sh::ThreadPool pool(1);
        const sh::ImageU8 guide(64, 47, 3);
        sgm.run(costs, out, sh::Rect::whole(64, 48), pool, &guide);
      },
      "a 64x47 guide for 64x48 costs");
  // The stereo configuration checks its semi-global settings.
  sh::StereoConfig c;
  c.width = 64;
  c.height = 48;
  c.num_disparities = 16;
  c.aggregation = sh::Aggregation::semiglobal;
  c.semi_global.p2 = 1;
  expect_error([&] { c.validate(); }, "p2 must be >= p1");
  expect_error([&] { sh::ConstrainedStereo stereo(c); }, "p2 must be >= p1");
}

}  // namespace

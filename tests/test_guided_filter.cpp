// The tiled, running-sum guided filter against a naive one written from He et al.'s
// definition (explicit windows, replicated borders, double precision).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "stereo/guide.hpp"
#include "stereo/guided_aggregation.hpp"

namespace {

class RandomCosts final : public sh::CostSource {
 public:
  RandomCosts(int w, int h, int num, unsigned seed)
      : w_(w), h_(h), num_(num), v_(static_cast<std::size_t>(w) * h * num) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> d(0, 63);
    for (auto& c : v_) c = static_cast<uint16_t>(d(rng));
  }
  int width() const override { return w_; }
  int height() const override { return h_; }
  int min_disparity() const override { return 0; }
  int num_disparities() const override { return num_; }
  void row(int y, int x0, int step, int n, uint16_t* out) const override {
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < num_; ++k) out[i * num_ + k] = at(x0 + i * step, y, k);
  }
  uint16_t at(int x, int y, int k) const { return v_[(static_cast<std::size_t>(y) * w_ + x) * num_ + k]; }

 private:
  int w_, h_, num_;
  std::vector<uint16_t> v_;
};

class VolumeSink final : public sh::AggregatedRowSink {
 public:
  VolumeSink(int w, int h, int num, double scale)
      : w_(w), num_(num), scale_(scale), v_(static_cast<std::size_t>(w) * h * num) {}
  void consume(int y, int x0, int n, const float* q) override {
    for (int i = 0; i < n * num_; ++i) v_[(static_cast<std::size_t>(y) * w_ + x0) * num_ + i] = q[i] / scale_;
  }
  double at(int x, int y, int k) const { return v_[(static_cast<std::size_t>(y) * w_ + x) * num_ + k]; }

 private:
  int w_, num_;
  double scale_;
  std::vector<double> v_;
};

using Plane = std::vector<double>;

// Box mean with replicated borders, by explicit summation.
Plane box(const Plane& p, int w, int h, int r) {
  Plane out(p.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) s += p[std::clamp(y + dy, 0, h - 1) * w + std::clamp(x + dx, 0, w - 1)];
      out[y * w + x] = s / ((2 * r + 1) * (2 * r + 1));
    }
  return out;
}

// He et al. Algorithm 1 (grey) / the colour form with the 3x3 covariance, up to the box
// means of a (C planes) and b.
std::vector<Plane> naive_mean_coefficients(const std::vector<Plane>& I, const Plane& p, int w, int h, int r,
                                           double eps) {
  const int C = static_cast<int>(I.size());
  const std::size_t n = p.size();
  std::vector<Plane> mI(C), mIp(C);
  for (int c = 0; c < C; ++c) {
    mI[c] = box(I[c], w, h, r);
    Plane ip(n);
    for (std::size_t i = 0; i < n; ++i) ip[i] = I[c][i] * p[i];
    mIp[c] = box(ip, w, h, r);
  }
  const Plane mp = box(p, w, h, r);
  std::vector<Plane> a(C, Plane(n));
  Plane b(n);
  std::vector<std::vector<Plane>> mII(C, std::vector<Plane>(C));
  for (int c = 0; c < C; ++c)
    for (int e = 0; e < C; ++e) {
      Plane ii(n);
      for (std::size_t i = 0; i < n; ++i) ii[i] = I[c][i] * I[e][i];
      mII[c][e] = box(ii, w, h, r);
    }
  for (std::size_t i = 0; i < n; ++i) {
    double S[3][3], v[3];
    for (int c = 0; c < C; ++c) {
      v[c] = mIp[c][i] - mI[c][i] * mp[i];
      for (int e = 0; e < C; ++e) S[c][e] = mII[c][e][i] - mI[c][i] * mI[e][i] + (c == e ? eps : 0);
    }
    if (C == 1) {
      a[0][i] = v[0] / S[0][0];
    } else {
      // Solve S a = v by Cramer's rule.
      auto det3 = [](double m[3][3]) {
        return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
      };
      const double d = det3(S);
      for (int c = 0; c < 3; ++c) {
        double M[3][3];
        for (int row = 0; row < 3; ++row)
          for (int col = 0; col < 3; ++col) M[row][col] = col == c ? v[row] : S[row][col];
        a[c][i] = det3(M) / d;
      }
    }
    b[i] = mp[i];
    for (int c = 0; c < C; ++c) b[i] -= a[c][i] * mI[c][i];
  }
  std::vector<Plane> means(C + 1);
  for (int c = 0; c < C; ++c) means[c] = box(a[c], w, h, r);
  means[C] = box(b, w, h, r);
  return means;
}

// The filter output at full resolution (w x h) from means on a grid subsampled by s:
// even pixels sit on the grid, odd ones halfway between two grid pixels.
Plane naive_output(const std::vector<Plane>& I, const std::vector<Plane>& means, int w, int h, int s) {
  const int C = static_cast<int>(I.size());
  const int gw = (w + s - 1) / s, gh = (h + s - 1) / s;
  auto grid = [&](const Plane& m, int x, int y) {
    auto at = [&](int gx, int gy) { return m[std::min(gy, gh - 1) * gw + std::min(gx, gw - 1)]; };
    if (s == 1) return at(x, y);
    const int gx = x / 2, gy = y / 2;
    const double h0 = x % 2 ? (at(gx, gy) + at(gx + 1, gy)) / 2 : at(gx, gy);
    const double h1 = x % 2 ? (at(gx, gy + 1) + at(gx + 1, gy + 1)) / 2 : at(gx, gy + 1);
    return y % 2 ? (h0 + h1) / 2 : h0;
  };
  Plane q(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double v = grid(means[C], x, y);
      for (int c = 0; c < C; ++c) v += grid(means[c], x, y) * I[c][y * w + x];
      q[y * w + x] = v;
    }
  return q;
}

struct Case {
  int channels, width, height, radius, threads;
  std::size_t budget;  // small budgets force several column tiles
  int subsample;       // radius is on the subsampled grid
};

class GuidedFilter : public ::testing::TestWithParam<Case> {};

// Costs span 0..63; the float32 running sums keep the filter within 2e-3 of it.
constexpr double kTolerance = 2e-3;

TEST_P(GuidedFilter, MatchesNaiveReference) {
  const auto [C, w, h, r, threads, budget, sub] = GetParam();
  const int num = 32;
  const float eps = 0.001f;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> d(0, 255);
  sh::ImageU8 guide(w, h, C);
  // A smooth ramp plus noise: realistic variances, and flat patches where eps matters.
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < C; ++c)
        guide.at(x, y, c) = static_cast<uint8_t>(x < w / 3 ? 100 + c : (x * 4 + y * 2 + d(rng) / 4 + 40 * c) % 256);
  RandomCosts costs(w, h, num, 3);
  sh::GuideStatistics stats(w, h, C, r, eps, sub);
  stats.compute(guide);
  std::vector<Plane> I(C, Plane(static_cast<std::size_t>(w) * h));
  for (int c = 0; c < C; ++c)
    for (int i = 0; i < w * h; ++i) I[c][i] = guide.pixels[i * C + c];
  // The grid: every sub-th pixel of every sub-th row.
  const int gw = (w + sub - 1) / sub, gh = (h + sub - 1) / sub;
  std::vector<Plane> Ig(C, Plane(static_cast<std::size_t>(gw) * gh));
  for (int c = 0; c < C; ++c)
    for (int y = 0; y < gh; ++y)
      for (int x = 0; x < gw; ++x) Ig[c][y * gw + x] = I[c][sub * y * w + sub * x];
  std::vector<Plane> reference;  // every seventh slice
  for (int k = 0; k < num; k += 7) {
    Plane p(static_cast<std::size_t>(gw) * gh);
    for (int y = 0; y < gh; ++y)
      for (int x = 0; x < gw; ++x) p[y * gw + x] = costs.at(sub * x, sub * y, k);
    reference.push_back(naive_output(I, naive_mean_coefficients(Ig, p, gw, gh, r, eps * 255.0 * 255.0), w, h, sub));
  }
  // Built for the volume's width, and wider (a narrowed search window).
  for (const int built : {num, num + 16}) {
    SCOPED_TRACE(built);
    sh::GuidedAggregation aggregation(sh::AggregationConfig{w, h, built, r, C, threads, budget, sub, {}});
    const double N = (2.0 * r + 1) * (2.0 * r + 1);
    VolumeSink sink(w, h, num, N * N);
    aggregation.run(costs, stats, sink);
    double worst = 0;
    for (int k = 0; k < num; k += 7)
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) worst = std::max(worst, std::abs(sink.at(x, y, k) - reference[k / 7][y * w + x]));
    EXPECT_LT(worst, kTolerance) << "tile width " << aggregation.tile_width();
  }
}

TEST(GuidedAggregation, RejectsAVolumeWiderThanBuilt) {
  RandomCosts costs(40, 12, 48, 3);
  sh::GuideStatistics stats(40, 12, 1, 2, 0.001f, 1);
  sh::ImageU8 guide(40, 12, 1, 100);
  stats.compute(guide);
  sh::GuidedAggregation aggregation(sh::AggregationConfig{40, 12, 32, 2, 1, 1, 1 << 20, 1, {}});
  VolumeSink sink(40, 12, 48, 1);
  try {
    aggregation.run(costs, stats, sink);
    ADD_FAILURE() << "accepted 48 disparities in an aggregation built for 32";
  } catch (const sh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("cost volume"), std::string::npos) << e.what();
  }
}

std::string case_name(const ::testing::TestParamInfo<Case>& p) {
  const Case& c = p.param;
  return (c.channels == 1 ? std::string("grey_") : std::string("rgb_")) + std::to_string(c.width) + "x" +
         std::to_string(c.height) + "_r" + std::to_string(c.radius) + "_t" + std::to_string(c.threads) + "_b" +
         std::to_string(c.budget) + "_s" + std::to_string(c.subsample);
}

INSTANTIATE_TEST_SUITE_P(Shapes, GuidedFilter,
                         ::testing::Values(Case{1, 61, 37, 3, 1, 1 << 20, 1}, Case{1, 61, 37, 3, 1, 40000, 1},
                                           Case{1, 40, 12, 5, 1, 1 << 20, 1}, Case{3, 47, 29, 2, 1, 1 << 20, 1},
                                           Case{3, 47, 29, 4, 1, 60000, 1},
                                           // fast guided filter: odd and even sizes, tiles
                                           Case{1, 61, 37, 2, 1, 1 << 20, 2}, Case{1, 64, 38, 3, 1, 20000, 2},
                                           Case{3, 47, 30, 2, 1, 30000, 2}),
                         case_name);
// Two and three workers over the column tiles.
INSTANTIATE_TEST_SUITE_P(ThreadedShapes, GuidedFilter,
                         ::testing::Values(Case{1, 61, 37, 3, 2, 40000, 1}, Case{3, 47, 29, 4, 3, 60000, 1},
                                           Case{1, 61, 37, 2, 2, 20000, 2}, Case{3, 47, 31, 2, 3, 30000, 2}),
                         case_name);

}  // namespace

// Every NEON kernel against its scalar twin: bit-exact for integers; the float kernels
// use the same operation order without fused multiply-add, so they are held exact too
// (tolerance 0), except on ARMv7 whose NEON flushes denormals (not reached here).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "simd/background_gmm.hpp"
#include "simd/census.hpp"
#include "simd/colour.hpp"
#include "simd/constrained_pull.hpp"
#include "simd/guided_kernels.hpp"
#include "simd/hamming_cost.hpp"
#include "simd/remap.hpp"
#include "simd/semi_global.hpp"
#include "simd/wta.hpp"

namespace {

std::mt19937 rng(12345);

template <typename T>
std::vector<T> random_vector(std::size_t n, int lo, int hi) {
  std::uniform_int_distribution<int> d(lo, hi);
  std::vector<T> v(n);
  for (auto& x : v) x = static_cast<T>(d(rng));
  return v;
}

std::vector<float> random_floats(std::size_t n, float lo, float hi) {
  std::uniform_real_distribution<float> d(lo, hi);
  std::vector<float> v(n);
  for (auto& x : v) x = d(rng);
  return v;
}

TEST(ColourKernel, GreyNeonMatchesScalar) {
  const int n = 16 * 5 + 7;
  const auto rgb = random_vector<uint8_t>(3 * n, 0, 255);
  std::vector<uint8_t> a(n), b(n);
  sh::simd::rgb_to_grey_neon(rgb.data(), n, a.data());
  sh::simd::rgb_to_grey_scalar(rgb.data(), n, b.data());
  EXPECT_EQ(a, b);
  const uint8_t white[3] = {255, 255, 255}, grey[3] = {77, 77, 77};
  sh::simd::rgb_to_grey_neon(white, 1, a.data());
  sh::simd::rgb_to_grey_neon(grey, 1, a.data() + 1);
  EXPECT_EQ(a[0], 255);
  EXPECT_EQ(a[1], 77);
}

// Random taps over a small source (blocks inside it), random fractions, and a count that
// leaves a scalar tail; the extreme fractions and levels are included.
struct RemapCase {
  int width = 37, height = 11, n = 8 * 9 + 5;
  std::vector<int32_t> tap;
  std::vector<uint8_t> frac_x, frac_y;

  explicit RemapCase(int channels) {
    std::uniform_int_distribution<int> x(0, width - 2), y(0, height - 2);
    for (int i = 0; i < n; ++i) tap.push_back(y(rng) * width + x(rng));
    frac_x = random_vector<uint8_t>(n, 0, 31);
    frac_y = random_vector<uint8_t>(n, 0, 31);
    frac_x[0] = frac_y[0] = 31;
    frac_x[1] = frac_y[1] = 0;
    source = random_vector<uint8_t>(static_cast<std::size_t>(width) * height * channels, 0, 255);
    std::fill(source.begin(), source.begin() + 2 * channels, uint8_t{255});
  }
  std::vector<uint8_t> source;
};

TEST(RemapKernel, RgbNeonMatchesScalar) {
  const RemapCase c(3);
  std::vector<uint8_t> a(3 * c.n), b(3 * c.n);
  sh::simd::remap_rgb_neon(c.source.data(), c.width, c.tap.data(), c.frac_x.data(), c.frac_y.data(), c.n, a.data());
  sh::simd::remap_rgb_scalar(c.source.data(), c.width, c.tap.data(), c.frac_x.data(), c.frac_y.data(), c.n, b.data());
  EXPECT_EQ(a, b);
}

TEST(RemapKernel, GreyNeonMatchesScalar) {
  const RemapCase c(1);
  std::vector<uint8_t> a(c.n), b(c.n);
  sh::simd::remap_grey_neon(c.source.data(), c.width, c.tap.data(), c.frac_x.data(), c.frac_y.data(), c.n, a.data());
  sh::simd::remap_grey_scalar(c.source.data(), c.width, c.tap.data(), c.frac_x.data(), c.frac_y.data(), c.n, b.data());
  EXPECT_EQ(a, b);
}

TEST(RemapKernel, BlendIsOpenCvsFixedPointBilinear) {
  // Weights (32 - fx)(32 - fy) .. fx fy over 1024, rounded: a quarter of the way right
  // and half way down between 0 | 100 over 200 | 40 is 0.375 * 0 + 0.125 * 100 + ...
  EXPECT_EQ(sh::simd::bilinear_blend(0, 100, 200, 40, 8, 16), 93);  // 0 + 12.5 + 75 + 5 = 92.5 -> 93
  EXPECT_EQ(sh::simd::bilinear_blend(255, 255, 255, 255, 31, 31), 255);
  EXPECT_EQ(sh::simd::bilinear_blend(10, 20, 30, 40, 0, 0), 10);
}

// Every Y, U and V value, the clamps at both ends among them, and a tail shorter than
// a vector.
TEST(ColourKernel, YuyvNeonMatchesScalar) {
  const int n = 16 * 40 + 6;
  auto yuyv = random_vector<uint8_t>(2 * n, 0, 255);
  for (int v = 0; v < 256; ++v) yuyv[v] = static_cast<uint8_t>(v);
  std::vector<uint8_t> a(3 * n), b(3 * n);
  sh::simd::yuyv_to_rgb_neon(yuyv.data(), n, a.data());
  sh::simd::yuyv_to_rgb_scalar(yuyv.data(), n, b.data());
  EXPECT_EQ(a, b);
}

TEST(ColourKernel, YuyvGivesBlackWhiteAndPrimaries) {
  // Limited-range BT.601 codes of black, white, red, green and blue (two pixels each).
  const uint8_t yuyv[] = {16, 128, 16, 128, 235, 128, 235, 128, 81, 90, 81, 240, 145, 54, 145, 34, 41, 240, 41, 110};
  uint8_t rgb[30];
  sh::simd::yuyv_to_rgb_neon(yuyv, 10, rgb);
  const int expected[5][3] = {{0, 0, 0}, {255, 255, 255}, {255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
  for (int c = 0; c < 5; ++c)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(rgb[6 * c + k], expected[c][k], 3) << "colour " << c << " channel " << k;
}

struct CensusCase {
  int width, win_w, win_h;
};

class CensusKernel : public ::testing::TestWithParam<CensusCase> {};

TEST_P(CensusKernel, NeonMatchesScalar) {
  const auto [width, ww, wh] = GetParam();
  const int px = ww / 2, py = wh / 2, stride = width + 2 * px;
  // Few grey levels so that ties (neighbour == centre) are common.
  const auto image = random_vector<uint8_t>(static_cast<std::size_t>(stride) * (2 * py + 3), 0, 7);
  for (int y = 0; y < 3; ++y) {
    const uint8_t* src = image.data() + (y + py) * stride + px;
    if (ww * wh - 1 > 32) {
      std::vector<uint64_t> a(width), b(width);
      sh::simd::census_row_u64_neon(src, stride, width, ww, wh, a.data());
      sh::simd::census_row_u64_scalar(src, stride, width, ww, wh, b.data());
      ASSERT_EQ(a, b);
    } else {
      std::vector<uint32_t> a(width), b(width);
      sh::simd::census_row_u32_neon(src, stride, width, ww, wh, a.data());
      sh::simd::census_row_u32_scalar(src, stride, width, ww, wh, b.data());
      ASSERT_EQ(a, b);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Windows, CensusKernel,
                         ::testing::Values(CensusCase{37, 5, 5}, CensusCase{64, 7, 7}, CensusCase{71, 9, 7},
                                           CensusCase{9, 9, 7}, CensusCase{16, 3, 3}, CensusCase{50, 5, 3}),
                         [](const auto& p) {
                           return std::string("w") + std::to_string(p.param.width) + "_" +
                                  std::to_string(p.param.win_w) + "x" + std::to_string(p.param.win_h);
                         });

TEST(CensusKernel, ScalarBitsFollowTheDocumentedOrder) {
  // 3x3 window: neighbours (-1,-1) (0,-1) (1,-1) (-1,0) (1,0) (-1,1) (0,1) (1,1).
  const uint8_t img[3][5] = {{9, 1, 9, 0, 0}, {1, 5, 9, 0, 0}, {9, 9, 1, 0, 0}};
  uint32_t word = 0;
  sh::simd::census_row_u32_scalar(&img[1][1], 5, 1, 3, 3, &word);
  EXPECT_EQ(word, 0b10001010u);  // darker: (0,-1) bit 1, (-1,0) bit 3, (1,1) bit 7
}

struct CostCase {
  int width, x0, x1, dmin, num;
};

class HammingKernel : public ::testing::TestWithParam<CostCase> {};

TEST_P(HammingKernel, NeonMatchesScalar) {
  const auto [width, x0, x1, dmin, num] = GetParam();
  const int front = std::max(0, -dmin), back = std::max(0, dmin + num - 1);
  std::vector<uint64_t> left(width), right(front + width + back);
  std::uniform_int_distribution<uint64_t> bits;
  for (auto& w : left) w = bits(rng) >> 2;
  for (auto& w : right) w = bits(rng) >> 2;
  std::vector<uint32_t> left32(left.begin(), left.end()), right32(right.begin(), right.end());
  const std::size_t n = static_cast<std::size_t>(x1 - x0) * num;
  std::vector<uint16_t> a(n), b(n);
  sh::simd::hamming_cost_row_u64_neon(left.data(), right.data() + front, width, x0, 1, x1 - x0, dmin, num, 62,
                                      a.data());
  sh::simd::hamming_cost_row_u64_scalar(left.data(), right.data() + front, width, x0, 1, x1 - x0, dmin, num, 62,
                                        b.data());
  ASSERT_EQ(a, b);
  sh::simd::hamming_cost_row_u32_neon(left32.data(), right32.data() + front, width, x0, 1, x1 - x0, dmin, num, 24,
                                      a.data());
  sh::simd::hamming_cost_row_u32_scalar(left32.data(), right32.data() + front, width, x0, 1, x1 - x0, dmin, num, 24,
                                        b.data());
  ASSERT_EQ(a, b);
  // Spot check against the definition.
  const int x = x1 - 1, k = std::min(num - 1, x - dmin);
  const uint64_t r = right[front + (width - 1 - (x - dmin - k))];
  EXPECT_EQ(b[static_cast<std::size_t>(x - x0) * num + k], __builtin_popcount(left32[x] ^ static_cast<uint32_t>(r)));
}

INSTANTIATE_TEST_SUITE_P(Ranges, HammingKernel,
                         ::testing::Values(CostCase{100, 0, 100, 0, 32}, CostCase{100, 10, 60, 5, 16},
                                           CostCase{300, 0, 300, 96, 128}, CostCase{40, 0, 40, 0, 48},
                                           CostCase{640, 600, 640, 100, 256}),
                         [](const auto& p) {
                           const CostCase& c = p.param;
                           return std::string("w") + std::to_string(c.width) + "_x" + std::to_string(c.x0) + "_" +
                                  std::to_string(c.x1) + "_d" + std::to_string(c.dmin) + "_n" + std::to_string(c.num);
                         });

TEST(HammingKernel, SteppedColumnsAreTheDenseOnes) {
  const int width = 90, num = 32, front = 0, dmin = 3;
  std::vector<uint64_t> left(width), right(width + dmin + num);
  std::uniform_int_distribution<uint64_t> bits;
  for (auto& w : left) w = bits(rng) >> 2;
  for (auto& w : right) w = bits(rng) >> 2;
  std::vector<uint16_t> dense(static_cast<std::size_t>(width) * num), stepped(static_cast<std::size_t>(30) * num);
  sh::simd::hamming_cost_row_u64_neon(left.data(), right.data() + front, width, 0, 1, width, dmin, num, 31,
                                      dense.data());
  sh::simd::hamming_cost_row_u64_neon(left.data(), right.data() + front, width, 1, 3, 30, dmin, num, 31,
                                      stepped.data());
  for (int i = 0; i < 30; ++i)
    for (int k = 0; k < num; ++k) ASSERT_EQ(stepped[i * num + k], dense[(1 + 3 * i) * num + k]);
}

TEST(HammingKernel, OutOfImageDisparitiesGetTheInvalidCost) {
  const int width = 40, num = 32;
  std::vector<uint64_t> left(width, 0), right(width + num, ~0ull);
  std::vector<uint16_t> c(static_cast<std::size_t>(width) * num);
  sh::simd::hamming_cost_row_u64_neon(left.data(), right.data(), width, 0, 1, width, 0, num, 99, c.data());
  for (int x = 0; x < width; ++x)
    for (int k = 0; k < num; ++k) EXPECT_EQ(c[x * num + k], k <= x ? 64 : 99) << x << " " << k;
}

template <int C>
void check_guided_kernels() {
  const int n_out = 23, r = 3, num = 32, n_in = n_out + 2 * r;
  const std::size_t in = static_cast<std::size_t>(n_in) * num, out = static_cast<std::size_t>(n_out) * num;
  auto p_new = random_vector<uint16_t>(in, 0, 64), p_old = random_vector<uint16_t>(in, 0, 64);
  auto g_new = random_vector<uint8_t>(n_in * C, 0, 255), g_old = random_vector<uint8_t>(n_in * C, 0, 255);
  std::vector<std::vector<uint32_t>> s1(C + 1), s2(C + 1);
  for (int q = 0; q <= C; ++q) {
    s1[q] = random_vector<uint32_t>(in, 100000, 200000);
    s2[q] = s1[q];
  }
  uint32_t* p1[4];
  uint32_t* p2[4];
  for (int q = 0; q <= C; ++q) {
    p1[q] = s1[q].data();
    p2[q] = s2[q].data();
  }
  sh::simd::vsum_update_neon<C>(p_new.data(), p_old.data(), g_new.data(), g_old.data(), n_in, num, p1);
  sh::simd::vsum_update_scalar<C>(p_new.data(), p_old.data(), g_new.data(), g_old.data(), n_in, num, p2);
  for (int q = 0; q <= C; ++q) ASSERT_EQ(s1[q], s2[q]) << "plane " << q;

  const int stride = sh::simd::guide_constant_stride(C);
  const auto consts = random_floats(static_cast<std::size_t>(n_out) * stride, 0.01f, 2.0f);
  std::vector<std::vector<float>> a1(C + 1, std::vector<float>(out)), a2 = a1;
  float* q1[4];
  float* q2[4];
  for (int q = 0; q <= C; ++q) {
    q1[q] = a1[q].data();
    q2[q] = a2[q].data();
  }
  sh::simd::box_coefficients_neon<C>(p1, n_out, r, num, consts.data(), q1, q1[C]);
  sh::simd::box_coefficients_scalar<C>(p2, n_out, r, num, consts.data(), q2, q2[C]);
  for (int q = 0; q <= C; ++q) ASSERT_EQ(a1[q], a2[q]) << "coefficient plane " << q;

  // Vertical float sums, then the output box.
  std::vector<std::vector<float>> v1(C + 1), v2;
  const std::size_t wide = static_cast<std::size_t>(n_out + 2 * r) * num;
  for (int q = 0; q <= C; ++q) v1[q] = random_floats(wide, -5.0f, 5.0f);
  v2 = v1;
  const auto fresh = random_floats(wide, -1.0f, 1.0f), stale = random_floats(wide, -1.0f, 1.0f);
  for (int q = 0; q <= C; ++q) {
    sh::simd::fsum_update_neon(fresh.data(), stale.data(), static_cast<int>(wide) - 3, v1[q].data());
    sh::simd::fsum_update_scalar(fresh.data(), stale.data(), static_cast<int>(wide) - 3, v2[q].data());
    ASSERT_EQ(v1[q], v2[q]);
  }
  const auto gain = random_floats(static_cast<std::size_t>(n_out) * C, 0.0f, 10000.0f);
  const float* c1[4];
  for (int q = 0; q <= C; ++q) c1[q] = v1[q].data();
  std::vector<float> o1(out), o2(out);
  sh::simd::box_output_neon<C>(c1, c1[C], n_out, r, num, gain.data(), o1.data());
  sh::simd::box_output_scalar<C>(c1, c1[C], n_out, r, num, gain.data(), o2.data());
  ASSERT_EQ(o1, o2);
}

template <int C>
void check_subsampled_kernels() {
  const int n_out = 19, r = 2, num = 32, planes = C + 1;
  const std::size_t wide = static_cast<std::size_t>(n_out + 2 * r) * num, out = static_cast<std::size_t>(n_out) * num;
  std::vector<std::vector<float>> v(planes), s1(planes, std::vector<float>(out)), s2 = s1;
  const float* vp[4];
  float* p1[4];
  float* p2[4];
  for (int q = 0; q < planes; ++q) {
    v[q] = random_floats(wide, -3.0f, 3.0f);
    vp[q] = v[q].data();
    p1[q] = s1[q].data();
    p2[q] = s2[q].data();
  }
  sh::simd::box_sums_neon(vp, planes, n_out, r, num, p1);
  sh::simd::box_sums_scalar(vp, planes, n_out, r, num, p2);
  for (int q = 0; q < planes; ++q) ASSERT_EQ(s1[q], s2[q]);

  const auto a = random_floats(out, -1, 1), b = random_floats(out, -1, 1);
  std::vector<float> m1(out), m2(out);
  sh::simd::midpoint_neon(a.data(), b.data(), static_cast<int>(out) - 1, m1.data());
  sh::simd::midpoint_scalar(a.data(), b.data(), static_cast<int>(out) - 1, m2.data());
  ASSERT_EQ(m1, m2);

  const int n_full = 2 * (n_out - 1) - 1;  // odd: the last column is a midpoint
  const auto gain = random_floats(static_cast<std::size_t>(n_full) * C, 0.0f, 1000.0f);
  const float* t[4];
  for (int q = 0; q < planes; ++q) t[q] = s1[q].data();
  std::vector<float> q1(static_cast<std::size_t>(n_full) * num), q2(q1.size());
  sh::simd::upsample_output_neon<C>(t, n_full, num, gain.data(), q1.data());
  sh::simd::upsample_output_scalar<C>(t, n_full, num, gain.data(), q2.data());
  ASSERT_EQ(q1, q2);
  // Column 3 sits halfway between grid columns 1 and 2.
  float expect = (s1[C][2 * num + 5] + s1[C][1 * num + 5]) * 0.5f;
  for (int c = 0; c < C; ++c) expect += (s1[c][1 * num + 5] + s1[c][2 * num + 5]) * 0.5f * gain[3 * C + c];
  EXPECT_NEAR(q2[3 * num + 5], expect, 1e-3f * (1.0f + std::abs(expect)));
}

TEST(GuidedKernels, GreyNeonMatchesScalar) {
  check_guided_kernels<1>();
}
TEST(GuidedKernels, SubsampledGreyNeonMatchesScalar) {
  check_subsampled_kernels<1>();
}
TEST(GuidedKernels, SubsampledRgbNeonMatchesScalar) {
  check_subsampled_kernels<3>();
}
TEST(GuidedKernels, RgbNeonMatchesScalar) {
  check_guided_kernels<3>();
}

TEST(WtaKernels, NeonMatchesScalar) {
  const int n = 37, num = 64;
  // Coarse values force ties: the first minimum must win in both; some costs negative.
  auto q = random_vector<int>(static_cast<std::size_t>(n) * num, -3, 20);
  std::vector<float> costs(q.begin(), q.end());
  std::vector<int16_t> k1(n), k2(n);
  std::vector<float> b1(n), b2(n), s1(n), s2(n);
  const int span = n + num;
  std::vector<uint32_t> r1(span, sh::simd::kNoRightMatch), r2 = r1;
  sh::simd::wta_neon(costs.data(), n, num, k1.data(), b1.data(), s1.data(), r1.data() + n - 1);
  sh::simd::wta_scalar(costs.data(), n, num, k2.data(), b2.data(), s2.data(), r2.data() + n - 1);
  EXPECT_EQ(k1, k2);
  EXPECT_EQ(b1, b2);
  EXPECT_EQ(s1, s2);
  EXPECT_EQ(r1, r2);
  // Each right key holds the minimum over its diagonal, with the smallest slot among ties.
  for (int s = 0; s < span - 1; ++s) {
    float best = 1e30f;
    int best_k = -1;
    for (int i = 0; i < n; ++i) {
      const int k = s - (n - 1) + i;
      if (k < 0 || k >= num) continue;
      const float v = std::max(0.0f, costs[i * num + k]);
      if (v < best || (v == best && k < best_k)) {
        best = v;
        best_k = k;
      }
    }
    if (best_k >= 0) {
      EXPECT_EQ(static_cast<int>(r1[s] & 0xffu), best_k) << s;
    }
  }
}

TEST(WtaKernels, SecondBestSkipsTheWinnersFlanks) {
  const int num = 64;
  std::vector<float> one(num, 10.0f);
  one[20] = 1.0f;
  one[21] = 2.0f;
  one[40] = 3.0f;
  int16_t k;
  float b, s;
  std::vector<uint32_t> keys(num, sh::simd::kNoRightMatch);
  sh::simd::wta_neon(one.data(), 1, num, &k, &b, &s, keys.data());
  EXPECT_EQ(k, 20);
  EXPECT_EQ(b, 1.0f);
  EXPECT_EQ(s, 3.0f);
}

// Lengths with and without a scalar tail, below one vector, and coarse values for ties.
TEST(WtaKernels, FirstMinIndexNeonMatchesScalar) {
  const int num = 64;
  auto q = random_vector<int>(static_cast<std::size_t>(num) * 200, -3, 20);
  const std::vector<float> costs(q.begin(), q.end());
  for (int trial = 0; trial < 200; ++trial) {
    const float* c = costs.data() + static_cast<std::ptrdiff_t>(trial) * num;
    for (int len = 1; len <= num; ++len)
      ASSERT_EQ(sh::simd::first_min_index_neon(c, len), sh::simd::first_min_index_scalar(c, len))
          << "trial " << trial << " len " << len;
  }
  std::vector<float> one(num, 5.0f);
  one[13] = one[45] = -1.0f;
  EXPECT_EQ(sh::simd::first_min_index_neon(one.data(), num), 13);
  one[60] = -2.0f;  // in the tail of a 61-long search, not in a 56-long one
  EXPECT_EQ(sh::simd::first_min_index_neon(one.data(), 61), 60);
  EXPECT_EQ(sh::simd::first_min_index_neon(one.data(), 56), 13);
}

// Lengths with and without a scalar tail; aggregated costs are sums of hundreds of costs
// (up to about 1e5), not whole numbers, so the two orders round differently and the
// tolerance is relative.
TEST(WtaKernels, SumNeonMatchesScalar) {
  const int num = 256;
  auto q = random_vector<int>(static_cast<std::size_t>(num) * 50, 0, 1000000);
  std::vector<float> costs(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) costs[i] = static_cast<float>(q[i]) / 7.0f;
  for (int trial = 0; trial < 50; ++trial) {
    const float* c = costs.data() + static_cast<std::ptrdiff_t>(trial) * num;
    for (int len = 0; len <= num; ++len) {
      const float scalar = sh::simd::sum_scalar(c, len);
      ASSERT_NEAR(sh::simd::sum_neon(c, len), scalar, 1e-5f * scalar) << "trial " << trial << " len " << len;
    }
  }
  const std::vector<float> ones(num, 1.0f);
  EXPECT_EQ(sh::simd::sum_neon(ones.data(), 131), 131.0f);
}

// Both weights, kept and replaced costs, fractional targets inside and outside the range,
// a cap that binds and one that does not, saturation at 65535, a scalar tail (num 37).
TEST(ConstrainedPullKernel, NeonMatchesScalar) {
  std::uniform_real_distribution<float> target(-20.0f, 180.0f);
  for (const int num : {64, 128, 37}) {
    for (int trial = 0; trial < 100; ++trial) {
      auto c1 = random_vector<uint16_t>(num, 0, trial % 10 == 0 ? 65535 : 64);
      auto c2 = c1;
      const float t = target(rng), weight = trial % 2 ? 2.0f : 0.5f;
      const float cap = trial % 3 ? 31.0f : 1e9f;
      const bool keep = trial % 4 != 0;
      sh::simd::pull_costs_neon(c1.data(), num, 96 - trial, t, weight, cap, keep);
      sh::simd::pull_costs_scalar(c2.data(), num, 96 - trial, t, weight, cap, keep);
      ASSERT_EQ(c1, c2) << "num " << num << " trial " << trial;
    }
  }
  std::vector<uint16_t> top(16, 65530);
  sh::simd::pull_costs_neon(top.data(), 16, 100, 90.0f, 2.0f, 1e9f, true);
  EXPECT_EQ(top, std::vector<uint16_t>(16, 65535));  // saturated, not wrapped
  std::vector<uint16_t> one(16, 10);
  sh::simd::pull_costs_neon(one.data(), 16, 100, 104.25f, 2.0f, 5.0f, true);
  EXPECT_EQ(one[4], 11);  // 10 + 0.5
  EXPECT_EQ(one[2], 15);  // 10 + min(5, 4.5), rounded
  EXPECT_EQ(one[0], 15);  // the cap
}

// Path steps from previous values near their minimum (the P1 and P2 choices both win)
// and far from it, penalties from none to the largest the stage allows, sums that carry
// over, widths with and without a scalar tail (num 5 has no vector body; 21 has a tail
// after two vectors).
TEST(SemiGlobalKernels, StepAndStartNeonMatchScalar) {
  for (const int num : {8, 16, 128, 13, 21, 5}) {
    for (int trial = 0; trial < 200; ++trial) {
      const int spread = trial % 2 ? 40 : 3000;
      const auto cost = random_vector<uint16_t>(num, 0, trial % 3 ? 3200 : 64);
      const auto prev = random_vector<uint16_t>(num, 1000, 1000 + spread);
      const uint16_t lowest = *std::min_element(prev.begin(), prev.end());
      const uint16_t p1 = static_cast<uint16_t>(trial % 5 == 0 ? 0 : 8 * (trial % 7));
      const uint16_t p2 = static_cast<uint16_t>(std::max<int>(p1, trial % 4 == 0 ? 13183 : 25 * (trial % 9)));
      // Sums added in place, then written from a separate input over stale values.
      auto sums1 = random_vector<uint16_t>(num, 0, 30000), sums2 = sums1;
      std::vector<uint16_t> out1(num), out2(num);
      const uint16_t low1 = sh::simd::sgm_step_neon(cost.data(), prev.data(), num, lowest, p1, p2, out1.data(),
                                                    sums1.data(), sums1.data());
      const uint16_t low2 = sh::simd::sgm_step_scalar(cost.data(), prev.data(), num, lowest, p1, p2, out2.data(),
                                                      sums2.data(), sums2.data());
      ASSERT_EQ(out1, out2) << "num " << num << " trial " << trial;
      ASSERT_EQ(sums1, sums2) << "num " << num << " trial " << trial;
      ASSERT_EQ(low1, low2) << "num " << num << " trial " << trial;
      ASSERT_EQ(low1, *std::min_element(out1.begin(), out1.end()));
      const auto sums_in = random_vector<uint16_t>(num, 0, 30000);
      auto written1 = random_vector<uint16_t>(num, 0, 65535), written2 = written1;
      sh::simd::sgm_step_neon(cost.data(), prev.data(), num, lowest, p1, p2, out1.data(), sums_in.data(),
                              written1.data());
      sh::simd::sgm_step_scalar(cost.data(), prev.data(), num, lowest, p1, p2, out2.data(), sums_in.data(),
                                written2.data());
      ASSERT_EQ(written1, written2) << "num " << num << " trial " << trial;
      for (int k = 0; k < num; ++k) ASSERT_EQ(written1[k], static_cast<uint16_t>(sums_in[k] + out1[k]));
      ASSERT_EQ(sh::simd::sgm_start_neon(cost.data(), num, out1.data(), sums1.data(), sums1.data()),
                sh::simd::sgm_start_scalar(cost.data(), num, out2.data(), sums2.data(), sums2.data()));
      ASSERT_EQ(out1, cost);
      ASSERT_EQ(sums1, sums2);
      sh::simd::sgm_start_neon(cost.data(), num, out1.data(), sums_in.data(), written1.data());
      sh::simd::sgm_start_scalar(cost.data(), num, out2.data(), sums_in.data(), written2.data());
      ASSERT_EQ(written1, written2);
      for (int k = 0; k < num; ++k) ASSERT_EQ(written1[k], static_cast<uint16_t>(sums_in[k] + cost[k]));
    }
  }
  // The recurrence by hand: one step down from a valley at k = 2.
  const std::vector<uint16_t> prev = {50, 20, 10, 20, 90, 90, 90, 90, 90};
  const std::vector<uint16_t> cost(9, 1);
  std::vector<uint16_t> out(9), sums(9, 0);
  EXPECT_EQ(sh::simd::sgm_step_neon(cost.data(), prev.data(), 9, 10, 4, 30, out.data(), sums.data(), sums.data()), 1);
  EXPECT_EQ(out, (std::vector<uint16_t>{1 + 14, 1 + 4, 1, 1 + 4, 1 + 14, 1 + 30, 1 + 30, 1 + 30, 1 + 30}));
  EXPECT_EQ(sums, out);
}

TEST(SemiGlobalKernels, CappedAddCopyAndWidenNeonMatchScalar) {
  for (const std::size_t n : {std::size_t{8}, std::size_t{1000}, std::size_t{1003}, std::size_t{3}}) {
    const auto costs = random_vector<uint16_t>(n, 0, 400);
    auto sums1 = random_vector<uint16_t>(n, 0, 65535), sums2 = sums1;
    for (const uint16_t cap : {uint16_t{128}, uint16_t{0xffff}}) {
      sh::simd::add_capped_neon(costs.data(), n, cap, sums1.data());
      sh::simd::add_capped_scalar(costs.data(), n, cap, sums2.data());
      ASSERT_EQ(sums1, sums2) << n;
      auto copy1 = random_vector<uint16_t>(n, 0, 65535), copy2 = copy1;
      sh::simd::copy_capped_neon(costs.data(), n, cap, copy1.data());
      sh::simd::copy_capped_scalar(costs.data(), n, cap, copy2.data());
      ASSERT_EQ(copy1, copy2) << n;
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(copy1[i], std::min(costs[i], cap));
    }
    std::vector<float> f1(n), f2(n);
    sh::simd::widen_to_float_neon(sums1.data(), n, f1.data());
    sh::simd::widen_to_float_scalar(sums1.data(), n, f2.data());
    ASSERT_EQ(f1, f2);
    EXPECT_EQ(f1[n - 1], static_cast<float>(sums1[n - 1]));
  }
}

// Both twins from an empty model over frames whose pixels are steady, flip between two
// colours, visit six (full mixtures, the weakest replaced), are new noise each frame or
// are steady with one-off colours now and then (components the prior drives out);
// 405 pixels: a scalar tail. Masks and every live component must agree bit for bit.
TEST(BackgroundGmmKernel, NeonMatchesScalar) {
  using namespace sh::simd;
  const int n = 8 * 50 + 5;
  std::vector<float> model_neon(gmm_model_size(n), 0.0f), model_scalar = model_neon;
  const auto palette = random_vector<uint8_t>(3 * 6, 0, 255);
  std::uniform_int_distribution<int> noise(-3, 3), pick(0, 5), any(0, 255);
  std::vector<uint8_t> rgb(3 * n), fg_neon(n), fg_scalar(n);
  auto live = [&](int i) {
    int count = 0;
    for (int m = 0; m < kGmmSlots; ++m) count += model_scalar[gmm_index(i, m, kGmmWeight)] > 0;
    return count;
  };
  std::vector<int> live_before(n);
  long foreground = 0, full = 0, dropped = 0;
  for (int t = 1; t <= 80; ++t) {
    for (int i = 0; i < n; ++i) {
      // A new colour every 9-14 frames, never the same twice: the prior drives each out,
      // for some pixels just as the next arrives (a drop in a frame without an owner).
      const int period = 9 + (i / 5) % 6;
      const bool one_off = t % period == (i / 30) % period;
      for (int c = 0; c < 3; ++c) {
        int v = 0;
        switch (i % 5) {
          case 0: v = 40 + i % 150 + 30 * c + noise(rng); break;
          case 1: v = palette[3 * (pick(rng) % 2) + c] + noise(rng); break;
          case 2: v = palette[3 * pick(rng) + c]; break;
          case 3: v = any(rng); break;
          default: v = one_off ? (40 + i % 150 + 30 * c + 67 * t) % 256 : 40 + i % 150 + 30 * c;
        }
        rgb[3 * i + c] = static_cast<uint8_t>(std::clamp(v, 0, 255));
      }
      live_before[i] = live(i);
    }
    const float alpha = 1.0f / static_cast<float>(std::min(2 * t, 30));
    const GmmStep step{alpha, alpha * 0.05f, 16, 9, 15, 4, 75, 0.9f};
    gmm_update_neon(rgb.data(), n, step, model_neon.data(), fg_neon.data());
    gmm_update_scalar(rgb.data(), n, step, model_scalar.data(), fg_scalar.data());
    ASSERT_EQ(fg_neon, fg_scalar) << "frame " << t;
    for (int i = 0; i < n; ++i) {
      foreground += fg_neon[i] != 0 && i % 5 != 3;
      dropped += live(i) < live_before[i];
      for (int m = 0; m < kGmmSlots; ++m) {
        const std::size_t weight = gmm_index(i, m, kGmmWeight);
        ASSERT_EQ(model_neon[weight], model_scalar[weight]) << "frame " << t << " pixel " << i << " slot " << m;
        if (model_scalar[weight] == 0) continue;  // a free slot: the rest is stale
        full += m == kGmmSlots - 1;
        for (int f = kGmmVariance; f < kGmmFields; ++f)
          ASSERT_EQ(model_neon[gmm_index(i, m, f)], model_scalar[gmm_index(i, m, f)])
              << "frame " << t << " pixel " << i << " slot " << m << " field " << f;
      }
    }
  }
  // Every path taken: new colours outside the noise, full mixtures, components dropped.
  EXPECT_GT(foreground, 80L * n / 50);
  EXPECT_GT(full, 80L * n / 8);
  EXPECT_GT(dropped, 80L * n / 100);
}

// Exact ties: an updated owner (0.5 * 0.5 + 0.5) or a new component (0.5) that only
// equals the component before it (0.5 * 1.5, 0.5 * 1) stays behind it, as the insertion
// does. alpha 0.5 and no pruning keep every value exact.
TEST(BackgroundGmmKernel, TiesKeepTheEarlierComponentFirst) {
  using namespace sh::simd;
  const int n = 8;
  std::vector<float> model(gmm_model_size(n), 0.0f);
  auto set = [&](int i, int m, float weight, float colour) {
    model[gmm_index(i, m, kGmmWeight)] = weight;
    model[gmm_index(i, m, kGmmVariance)] = 15;
    for (int f = kGmmMeanR; f <= kGmmMeanB; ++f) model[gmm_index(i, m, f)] = colour;
  };
  for (int i = 0; i < n; ++i) {
    set(i, 0, i % 2 ? 1.0f : 1.5f, 200);
    if (i % 2 == 0) set(i, 1, 0.5f, 100);  // the owner of the frame's colour
  }
  const std::vector<uint8_t> rgb(3 * n, 100);
  const GmmStep step{0.5f, 0.0f, 16, 9, 15, 4, 75, 0.9f};
  std::vector<float> scalar = model;
  std::vector<uint8_t> fg_neon(n), fg_scalar(n);
  gmm_update_neon(rgb.data(), n, step, model.data(), fg_neon.data());
  gmm_update_scalar(rgb.data(), n, step, scalar.data(), fg_scalar.data());
  EXPECT_EQ(model, scalar);
  EXPECT_EQ(fg_neon, fg_scalar);
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(model[gmm_index(i, 0, kGmmMeanR)], 200.0f) << i;
    EXPECT_EQ(model[gmm_index(i, 1, kGmmMeanR)], 100.0f) << i;
    EXPECT_EQ(model[gmm_index(i, 0, kGmmWeight)], model[gmm_index(i, 1, kGmmWeight)]) << i;
  }
}

}  // namespace

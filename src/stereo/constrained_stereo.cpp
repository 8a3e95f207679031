#include "stereo/constrained_stereo.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/buffer_list.hpp"
#include "core/error.hpp"
#include "simd/constrained_pull.hpp"
#include "simd/wta.hpp"

namespace sh {
namespace {

// An occluded pixel's fill replaces D^N only if its cost plus this is below D^N's
// (census bits; so at least 2 lower).
constexpr int kFillMargin = 1;

// An occluded run is explained by the step on its right when its width equals that step
// in disparity within this many pixels, the step is at least kMinStep and the surface on
// its left is settled: its kSettled pixels next to the run consistent and each within
// 1 px of the one next to the run.
constexpr float kStepTolerance = 2;
constexpr float kMinStep = 2;
constexpr int kSettled = 3;

// A cost volume that rewrites another's rows.
class DerivedCost : public CostSource {
 public:
  explicit DerivedCost(const CostSource& inner) : inner_(inner) {}
  int width() const override { return inner_.width(); }
  int height() const override { return inner_.height(); }
  int min_disparity() const override { return inner_.min_disparity(); }
  int num_disparities() const override { return inner_.num_disparities(); }

 protected:
  const CostSource& inner_;
};

}  // namespace

// N: the matching cost with occluded pixels' costs set to zero, so that aggregation fills
// them from their neighbours alone.
class ConstrainedStereo::MaskedCost final : public DerivedCost {
 public:
  MaskedCost(const CostSource& inner, const ImageU8& occluded) : DerivedCost(inner), occluded_(occluded) {}
  void row(int y, int x0, int step, int n, std::uint16_t* out) const override {
    inner_.row(y, x0, step, n, out);
    const std::uint8_t* occluded = occluded_.row(y);
    const int num = num_disparities();
    for (int i = 0; i < n; ++i)
      if (occluded[x0 + i * step]) std::fill_n(out + i * num, num, std::uint16_t{0});
  }

 private:
  const ImageU8& occluded_;
};

// M with the step 3 constraints towards D^N or the first pass.
class ConstrainedStereo::ConstrainedCost final : public DerivedCost {
 public:
  ConstrainedCost(const CensusCost& inner, const StereoResult& first, const ImageF32& targets, const int& hand_floor,
                  const ConstrainedConfig& config)
      : DerivedCost(inner),
        first_(first),
        targets_(targets),
        hand_floor_(hand_floor),
        config_(config),
        cap_(config.truncate * inner.invalid_cost()) {}
  void row(int y, int x0, int step, int n, std::uint16_t* out) const override {
    inner_.row(y, x0, step, n, out);
    const std::uint8_t* occluded = first_.occluded.row(y);
    const std::uint8_t* unstable = first_.unstable.row(y);
    const float* target = targets_.row(y);
    const int num = num_disparities(), d0 = min_disparity();
    const float* fill = first_.disparity.row(y);
    for (int i = 0; i < n; ++i) {
      const int x = x0 + i * step;
      // A consistent pixel is held only within the hand's depth, where its target is its
      // own disparity.
      const bool consistent = !(occluded[x] || unstable[x]);
      if (target[x] < 0 || (consistent && (config_.hold == 0 || hand_floor_ < 0 || fill[x] < hand_floor_))) continue;
      const float weight = occluded[x] ? config_.alpha : unstable[x] ? config_.beta : config_.hold;
      simd::pull_costs_neon(out + i * num, num, d0, target[x], weight, cap_, !occluded[x]);
    }
  }

 private:
  const StereoResult& first_;
  const ImageF32& targets_;
  const int& hand_floor_;
  ConstrainedConfig config_;
  float cap_;
};

// Winner-take-all with parabola sub-pixel refinement; -1 where no disparity reaches the
// right image. With `mean`, also each pixel's mean cost over the disparities it reaches.
class ConstrainedStereo::WinnerSink final : public AggregatedRowSink {
 public:
  WinnerSink(ImageF32& out, const StereoConfig& window, ImageF32* mean = nullptr)
      : out_(out), window_(window), mean_(mean) {}
  void consume(int y, int x0, int n, const float* q) override {
    const int d0 = window_.min_disparity, num = window_.num_disparities;
    float* row = out_.row(y);
    for (int i = 0; i < n; ++i) {
      const int x = x0 + i;
      if (x - d0 < 0) {
        row[x] = -1;
        continue;
      }
      const float* c = q + static_cast<std::ptrdiff_t>(i) * num;
      const int reach = std::min(num, x - d0 + 1);  // disparities whose match is in the image
      const int best = simd::first_min_index_neon(c, reach);
      if (mean_) mean_->row(y)[x] = simd::sum_neon(c, reach) / static_cast<float>(reach);
      float d = static_cast<float>(best);
      if (best > 0 && best + 1 < reach) {
        const float denom = c[best - 1] - 2 * c[best] + c[best + 1];
        if (denom > 0) d += 0.5f * (c[best - 1] - c[best + 1]) / denom;
      }
      row[x] = d0 + d;
    }
  }

 private:
  ImageF32& out_;
  const StereoConfig& window_;
  ImageF32* mean_;
};

ConstrainedStereo::ConstrainedStereo(const StereoConfig& stereo, const ConstrainedConfig& constrained)
    : constrained_(constrained),
      traditional_(stereo),
      skin_guide_(stereo.width, stereo.height, 1, grid_radius(stereo), stereo.eps, stereo.subsample),
      skin_aggregation_(aggregation_config(stereo, 1)),
      skin_disparity_(stereo.width, stereo.height),
      support_(stereo.width, stereo.height),
      targets_(stereo.width, stereo.height),
      disparity_(stereo.width, stereo.height),
      unsupported_(stereo.width, stereo.height),
      support_sample_(static_cast<std::size_t>((stereo.width + 1) / 2) * ((stereo.height + 1) / 2)),
      masked_(std::make_unique<MaskedCost>(traditional_.matching_cost(), traditional_.result().occluded)),
      constrained_cost_(std::make_unique<ConstrainedCost>(traditional_.matching_cost(), traditional_.result(), targets_,
                                                          hand_floor_, constrained)),
      skin_winner_(std::make_unique<WinnerSink>(skin_disparity_, traditional_.config(),
                                                constrained.min_support > 0 ? &support_ : nullptr)),
      winner_(std::make_unique<WinnerSink>(disparity_, traditional_.config())) {
  for (const float weight : {constrained.alpha, constrained.beta, constrained.hold})
    if (!(weight >= 0) || !std::isfinite(weight))
      throw Error("constrained stereo: alpha, beta and hold must be finite and not negative; got alpha " +
                  std::to_string(constrained.alpha) + ", beta " + std::to_string(constrained.beta) + ", hold " +
                  std::to_string(constrained.hold));
  if (!(constrained.min_support >= 0) || !std::isfinite(constrained.min_support))
    throw Error("constrained stereo: min_support must be finite and not negative; got " +
                std::to_string(constrained.min_support));
}

ConstrainedStereo::~ConstrainedStereo() = default;

const ImageF32& ConstrainedStereo::compute(const ImageU8& left, const ImageU8& right, const ImageU8& skin) {
  const StereoConfig& c = traditional_.config();
  if (skin.width != c.width || skin.height != c.height || skin.channels != 1)
    throw Error("constrained stereo: P_skin must be one channel of " + std::to_string(c.width) + "x" +
                std::to_string(c.height));
  traditional_.compute(left, right);
  const Rect& region = traditional_.region();
  if (region != Rect::whole(c.width, c.height)) {
    for (ImageF32* im : {&skin_disparity_, &targets_, &disparity_})
      std::fill(im->pixels.begin(), im->pixels.end(), -1.0f);
    std::fill(unsupported_.pixels.begin(), unsupported_.pixels.end(), std::uint8_t{0});
  }
  skin_guide_.compute(skin);
  skin_aggregation_.run(*masked_, skin_guide_, *skin_winner_, region);
  mark_unsupported(region);
  choose_targets(region);
  // The colour image may guide a semi-global last pass (edge_step > 0; the paper's last
  // pass is guided by it). The traditional pass's P2 takes no edges: its right view is
  // read from the left volume, where the left image's edges lie off the right one's.
  traditional_.aggregate(*constrained_cost_, *winner_, &left);
  return disparity_;
}

// The mean aggregated cost is the weight of the pixels not occluded times their mean
// cost, which texture moves too; so the reference is a typical consistent pixel's, the
// median over every second one on every second row.
void ConstrainedStereo::mark_unsupported(const Rect& region) {
  if (constrained_.min_support <= 0) return;  // nothing written since construction
  const StereoResult& first = traditional_.result();
  std::size_t n = 0;
  for (int y = region.y0; y < region.y1; y += 2)
    for (int x = region.x0; x < region.x1; x += 2)
      if (!first.occluded.at(x, y) && !first.unstable.at(x, y) && skin_disparity_.at(x, y) >= 0)
        support_sample_[n++] = support_.at(x, y);
  float bar = -std::numeric_limits<float>::infinity();  // no consistent pixel: none is marked
  if (n > 0) {
    const auto middle = support_sample_.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(support_sample_.begin(), middle, support_sample_.begin() + static_cast<std::ptrdiff_t>(n));
    bar = constrained_.min_support * *middle;
  }
  for (int y = region.y0; y < region.y1; ++y) {
    const std::uint8_t* occluded = first.occluded.row(y);
    const float* skin_disparity = skin_disparity_.row(y);
    const float* support = support_.row(y);
    std::uint8_t* out = unsupported_.row(y);
    for (int x = region.x0; x < region.x1; ++x)
      out[x] = occluded[x] && skin_disparity[x] >= 0 && support[x] < bar ? 255 : 0;
  }
}

// The fill must be no farther than the hand's far end: beyond it, it is the
// background's, often a winner at the window's lower edge. At a pixel not occluded the
// first pass's disparity is its own winner, seen in both views and on either side of
// D^N; within that depth it is the target, and the pull then holds it against its
// neighbours' targets (on the benchmark D^N is the worse target at unstable pixels even
// where it matches better). An occluded pixel's fill must also be farther than D^N (a
// hidden surface lies behind the one that hides it) and match better: a pixel wrongly
// flagged (most flagged hand pixels are) matches its true disparity better than the
// other. Costs are capped at a random match's, so a fill that matches no better than
// chance never wins.
// In a run that the step on its right explains (its width is the step's disparity) the
// pixels are the far side of that step, truly hidden: they take the fill, which is the
// surface on the run's left, within the hand's depth as above but without the other two
// tests. Flat skin often fails the cost margin there, and D^N may lie beyond the step.
void ConstrainedStereo::choose_targets(const Rect& region) {
  const StereoResult& first = traditional_.result();
  const CensusCost& census = traditional_.matching_cost();
  // The pixel's best cost within d +- 1 (d is sub-pixel), on the transformed row at or
  // above y.
  auto match_cost = [&](int x, int y, float d) {
    const int whole = static_cast<int>(std::lround(d)), row = y - y % census.row_step();
    int best = census.invalid_cost();
    for (int k = whole - 1; k <= whole + 1; ++k) best = std::min<int>(best, census.cost(x, row, k));
    return best;
  };
  for (int y = region.y0; y < region.y1; ++y) {
    const float* skin_disparity = skin_disparity_.row(y);
    const float* fill = first.disparity.row(y);
    const std::uint8_t* occluded = first.occluded.row(y);
    const std::uint8_t* unstable = first.unstable.row(y);
    float* target = targets_.row(y);
    std::copy(skin_disparity + region.x0, skin_disparity + region.x1, target + region.x0);
    if (hand_floor_ < 0) continue;
    for (int x = region.x0; x < region.x1; ++x) {
      if (skin_disparity[x] < 0 || fill[x] < hand_floor_) continue;
      if (!occluded[x] || (fill[x] < skin_disparity[x] &&
                           match_cost(x, y, fill[x]) + kFillMargin < match_cost(x, y, skin_disparity[x])))
        target[x] = fill[x];
    }
    auto settled_left_of = [&](int a) {
      for (int k = 1; k <= kSettled; ++k)
        if (occluded[a - k] || unstable[a - k] || std::fabs(fill[a - k] - fill[a - 1]) > 1.0f) return false;
      return true;
    };
    for (int a = region.x0 + kSettled; a < region.x1; ++a) {
      if (!occluded[a] || occluded[a - 1]) continue;
      int b = a;
      while (b < region.x1 && occluded[b]) ++b;
      if (b == region.x1) break;
      const float far = fill[a - 1], step = fill[b] - far;
      if (far >= hand_floor_ && step >= kMinStep && std::fabs(static_cast<float>(b - a) - step) <= kStepTolerance &&
          settled_left_of(a))
        for (int x = a; x < b; ++x)
          if (skin_disparity[x] >= 0) target[x] = fill[x];
      a = b;
    }
  }
}

void ConstrainedStereo::account(BufferList& buffers) const {
  traditional_.account(buffers);
  auto section = buffers.section("skin pass");
  {
    auto guide = buffers.section("guide");
    skin_guide_.account(buffers);
  }
  {
    auto aggregation = buffers.section("guided aggregation");
    skin_aggregation_.account(buffers);
  }
  buffers.add("disparities and support", heap_bytes(skin_disparity_) + heap_bytes(support_) + heap_bytes(targets_) +
                                             heap_bytes(disparity_) + heap_bytes(unsupported_) +
                                             heap_bytes(support_sample_));
}

}  // namespace sh

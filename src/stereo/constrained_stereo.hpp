#pragma once
#include <memory>
#include <vector>

#include "stereo/stereo.hpp"

namespace sh {

// The paper's constrained stereo matching (Sec. 4.2), after the traditional pass:
//  1. N_p(d) = 0 where p is occluded (left-right check), else M_p(d);
//  2. aggregate N with P_skin as the guide; winner-take-all gives D^N;
//  3. M_p(d) <- alpha |d - D^N_p| where p is occluded, M_p(d) + beta |d - D^N_p| where it
//     is unstable (cost confidence < 0.04);
//  4. aggregate M with the colour image as the guide; winner-take-all gives the disparity.
// Beyond the paper, step 3's target at an occluded pixel is the first pass's fill instead
// of D^N where that fill is farther, within the hand's depth (set_hand_floor) and a
// better match: a part of the hand hidden by a finger then takes the part's disparity,
// where D^N, a box over the skin, gives it the finger's. In a run of occluded pixels
// whose width is the disparity step on its right (the geometry of a hidden surface) the
// fill needs only to lie within the hand's depth. An unstable (not occluded) pixel's
// target is its own first-pass winner where that is no farther than the hand's far end:
// a winner of low confidence is still, on the benchmark, a better target than D^N, a
// smoothing over the skin. And a consistent pixel there is held at its first-pass
// disparity (weight `hold`), where the paper leaves its cost as it is.
// Also beyond the paper: D^N at an occluded pixel is only as good as the consistent
// pixels the skin-guided pass draws on. Where they carry too little weight (a skin-coloured
// surface that fails the left-right check all over, such as a face beyond the search
// window), its depth is unknown: unsupported() marks it, and the segmenter leaves it out.
// Costs are census bit counts, so the pulls are in bits per pixel of disparity.
struct ConstrainedConfig {
  float alpha = 2.0f;
  float beta = 0.5f;
  // Not the paper's: the pull that holds a consistent pixel within the hand's depth at
  // its first-pass disparity, so that the flagged pixels' targets do not carry it off.
  float hold = 8.0f;
  // The pull is truncated at this many random-match costs (half the census bits): an
  // unbounded one spans hundreds of bits, and the guided filter's negative weights then
  // carry it into the neighbours.
  float truncate = 1.0f;
  // An occluded pixel is unsupported where the skin-guided pass's mean cost over the
  // disparity window, which N's zeros lower in proportion to the occluded pixels' weight,
  // is below this share of the median consistent pixel's. 0: none is.
  float min_support = 0.4f;
};

class ConstrainedStereo {
 public:
  ConstrainedStereo(const StereoConfig& stereo, const ConstrainedConfig& constrained = {});
  ~ConstrainedStereo();

  // P_skin in 1/255 steps, the size of the images.
  const ImageF32& compute(const ImageU8& left, const ImageU8& right, const ImageU8& skin);
  void set_window(int d, int num) { traditional_.set_window(d, num); }
  // The far end of the hand in the previous frame (DisparityWindow::hand_floor); < 0
  // (no hand) keeps D^N as every pixel's target.
  void set_hand_floor(int d) { hand_floor_ = d; }
  // As TraditionalStereo::set_region, for every pass.
  void set_region(const Rect& region) { traditional_.set_region(region); }
  const Rect& region() const { return traditional_.region(); }
  const StereoConfig& config() const { return traditional_.config(); }

  const StereoResult& traditional() const { return traditional_.result(); }
  const ImageF32& skin_disparity() const { return skin_disparity_; }  // D^N
  const ImageF32& targets() const { return targets_; }                // step 3's, D^N or the first pass's
  const ImageF32& disparity() const { return disparity_; }
  // 255 at occluded pixels whose D^N rests on too few consistent pixels (min_support).
  const ImageU8& unsupported() const { return unsupported_; }
  void account(BufferList& buffers) const;
  const ThreadPool& pool() const { return traditional_.pool(); }

 private:
  class MaskedCost;
  class ConstrainedCost;
  class WinnerSink;

  // D^N, or the first pass's disparity where the rules above pick it.
  void choose_targets(const Rect& region);
  void mark_unsupported(const Rect& region);

  ConstrainedConfig constrained_;
  int hand_floor_ = -1;
  TraditionalStereo traditional_;
  GuideStatistics skin_guide_;
  GuidedAggregation skin_aggregation_;
  ImageF32 skin_disparity_, support_, targets_, disparity_;
  ImageU8 unsupported_;
  std::vector<float> support_sample_;
  std::unique_ptr<MaskedCost> masked_;
  std::unique_ptr<ConstrainedCost> constrained_cost_;
  std::unique_ptr<WinnerSink> skin_winner_, winner_;
};

}  // namespace sh

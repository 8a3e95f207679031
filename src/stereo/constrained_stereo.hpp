#pragma once
#include <memory>

#include "stereo/stereo.hpp"

namespace sh {

// The paper's constrained stereo matching (Sec. 4.2), after the traditional pass:
//  1. N_p(d) = 0 where p is occluded (left-right check), else M_p(d);
//  2. aggregate N with P_skin as the guide; winner-take-all gives D^N;
//  3. M_p(d) <- alpha |d - D^N_p| where p is occluded, M_p(d) + beta |d - D^N_p| where it
//     is unstable (cost confidence < 0.04);
//  4. aggregate M with the colour image as the guide; winner-take-all gives the disparity.
// Costs are census bit counts, so alpha and beta are in bits per pixel of disparity.
struct ConstrainedConfig {
  float alpha = 2.0f;
  float beta = 0.5f;
  // The pull is truncated at this many random-match costs (half the census bits): an
  // unbounded one spans hundreds of bits, and the guided filter's negative weights then
  // carry it into the neighbours.
  float truncate = 1.0f;
};

class ConstrainedStereo {
 public:
  ConstrainedStereo(const StereoConfig& stereo, const ConstrainedConfig& constrained = {});
  ~ConstrainedStereo();

  // P_skin in 1/255 steps, the size of the images.
  const ImageF32& compute(const ImageU8& left, const ImageU8& right, const ImageU8& skin);
  void set_window(int d, int num) { traditional_.set_window(d, num); }
  // As TraditionalStereo::set_region, for every pass.
  void set_region(const Rect& region) { traditional_.set_region(region); }
  const Rect& region() const { return traditional_.region(); }
  const StereoConfig& config() const { return traditional_.config(); }

  const StereoResult& traditional() const { return traditional_.result(); }
  const ImageF32& skin_disparity() const { return skin_disparity_; }  // D^N
  const ImageF32& disparity() const { return disparity_; }

 private:
  class MaskedCost;
  class ConstrainedCost;
  class WinnerSink;

  ConstrainedConfig constrained_;
  TraditionalStereo traditional_;
  GuideStatistics skin_guide_;
  GuidedAggregation skin_aggregation_;
  ImageF32 skin_disparity_, disparity_;
  std::unique_ptr<MaskedCost> masked_;
  std::unique_ptr<ConstrainedCost> constrained_cost_;
  std::unique_ptr<WinnerSink> skin_winner_, winner_;
};

}  // namespace sh

#pragma once
#include <vector>

#include "image/image.hpp"
#include "simd/background_gmm.hpp"

namespace sh {

// Adaptive Gaussian-mixture background subtraction after Zivkovic (2004), "Improved
// adaptive Gaussian mixture model for background subtraction": per pixel up to
// simd::kGmmSlots (4) isotropic RGB Gaussians whose number adapts (components whose weight the
// Dirichlet prior c_T drives below zero are dropped). Memory is fixed at construction.
struct BackgroundGmmConfig {
  int history = 500;            // T: the learning rate is 1 / T once T frames are seen
  float var_threshold = 16;     // squared Mahalanobis distance: background match
  float var_threshold_gen = 9;  // squared Mahalanobis distance: update an existing component
  float var_init = 15;          // variance of a new component (8-bit units squared)
  float var_min = 4, var_max = 75;
  float complexity = 0.05f;       // c_T
  float background_ratio = 0.9f;  // 1 - c_f: weight share that makes up the background
};

// The kernel's parameters for the frame that makes frames_seen: until T frames are seen a
// rate that falls with them (1 / 2t: a fast start that still lets a moving hand stay
// foreground for a few frames), then 1 / T.
simd::GmmStep gmm_step(const BackgroundGmmConfig& config, int frames_seen);

class BackgroundGmm {
 public:
  BackgroundGmm(int width, int height, const BackgroundGmmConfig& config = {});

  // Classifies each pixel of an RGB frame against the model, then updates the model with
  // it; foreground gets 255.
  void apply(const ImageU8& frame, ImageU8& foreground);
  int frames_seen() const { return frames_; }

 private:
  int width_, height_;
  BackgroundGmmConfig config_;
  // The mixtures by blocks of four pixels (layout: simd/background_gmm.hpp).
  std::vector<float> model_;
  int frames_ = 0;
};

}  // namespace sh

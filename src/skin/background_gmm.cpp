#include "skin/background_gmm.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace sh {

static_assert(BackgroundGmm::kMaxComponents == simd::kGmmSlots);

simd::GmmStep gmm_step(const BackgroundGmmConfig& config, int frames_seen) {
  const float alpha = 1.0f / static_cast<float>(std::min(2 * frames_seen, config.history));
  return {alpha,
          alpha * config.complexity,
          config.var_threshold,
          config.var_threshold_gen,
          config.var_init,
          config.var_min,
          config.var_max,
          config.background_ratio};
}

BackgroundGmm::BackgroundGmm(int width, int height, const BackgroundGmmConfig& config)
    : width_(width), height_(height), config_(config) {
  if (width < 1 || height < 1) throw Error("background model: bad size");
  if (config.history < 1) throw Error("background model: history must be at least 1");
  model_.assign(simd::gmm_model_size(width * height), 0.0f);
}

void BackgroundGmm::apply(const ImageU8& frame, ImageU8& foreground) {
  if (frame.width != width_ || frame.height != height_ || frame.channels != 3)
    throw Error("background model: frame is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                ", the model " + std::to_string(width_) + "x" + std::to_string(height_) + " RGB");
  ++frames_;
  const int n = width_ * height_;
  simd::gmm_update_neon(frame.pixels.data(), n, gmm_step(config_, frames_), model_.data(), foreground.pixels.data());
}

}  // namespace sh

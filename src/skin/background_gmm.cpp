#include "skin/background_gmm.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace sh {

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
  // Beyond these a live component's weight can reach 0 (the kernel's mark of a free slot).
  if (!(config.complexity >= 0 && config.complexity < 1))
    throw Error("background model: complexity c_T must lie in [0, 1); got " + std::to_string(config.complexity));
  if (!(config.var_min > 0 && config.var_min <= config.var_init && config.var_init <= config.var_max))
    throw Error("background model: variances must satisfy 0 < var_min <= var_init <= var_max");
  if (!(config.var_threshold > 0) || !(config.var_threshold_gen > 0))
    throw Error("background model: var_threshold and var_threshold_gen must be positive");
  if (!(config.background_ratio > 0 && config.background_ratio <= 1))
    throw Error("background model: background_ratio must lie in (0, 1]; got " +
                std::to_string(config.background_ratio));
  model_.assign(simd::gmm_model_size(width * height), 0.0f);
}

void BackgroundGmm::apply(const ImageU8& frame, ImageU8& foreground) {
  if (frame.width != width_ || frame.height != height_ || frame.channels != 3)
    throw Error("background model: frame is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                ", the model " + std::to_string(width_) + "x" + std::to_string(height_) + " RGB");
  if (foreground.width != width_ || foreground.height != height_ || foreground.channels != 1)
    throw Error("background model: the foreground image is not one channel of " + std::to_string(width_) + "x" +
                std::to_string(height_));
  ++frames_;
  const int n = width_ * height_;
  simd::gmm_update_neon(frame.pixels.data(), n, gmm_step(config_, frames_), model_.data(), foreground.pixels.data());
}

}  // namespace sh

#include "skin/background_gmm.hpp"

#include <algorithm>
#include <utility>

#include "core/error.hpp"

namespace sh {

BackgroundGmm::BackgroundGmm(int width, int height, const BackgroundGmmConfig& config)
    : width_(width),
      height_(height),
      config_(config),
      components_(static_cast<std::size_t>(width) * height * kMaxComponents),
      used_(static_cast<std::size_t>(width) * height, 0) {
  if (width < 1 || height < 1) throw Error("background model: bad size");
  if (config.history < 1) throw Error("background model: history must be at least 1");
}

void BackgroundGmm::apply(const ImageU8& frame, ImageU8& foreground) {
  if (frame.width != width_ || frame.height != height_ || frame.channels != 3)
    throw Error("background model: frame is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                ", the model " + std::to_string(width_) + "x" + std::to_string(height_) + " RGB");
  ++frames_;
  // Until T frames are seen, a rate that falls with the frames seen (1 / 2t: a fast start
  // that still lets a moving hand stay foreground for a few frames).
  const float alpha = 1.0f / static_cast<float>(std::min(2 * frames_, config_.history));
  const float prune = alpha * config_.complexity;
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  for (std::size_t i = 0; i < n; ++i) {
    Component* c = &components_[i * kMaxComponents];
    int used = used_[i];
    const float x[3] = {static_cast<float>(frame.pixels[3 * i]), static_cast<float>(frame.pixels[3 * i + 1]),
                        static_cast<float>(frame.pixels[3 * i + 2])};
    bool background = false, owned = false;
    float total = 0, share = 0;
    for (int m = 0; m < used; ++m) {
      const float d0 = x[0] - c[m].mean[0], d1 = x[1] - c[m].mean[1], d2 = x[2] - c[m].mean[2];
      const float dist2 = d0 * d0 + d1 * d1 + d2 * d2;
      // Components are sorted by weight: the first ones up to the background ratio model
      // the background.
      if (share < config_.background_ratio && dist2 < config_.var_threshold * c[m].variance) background = true;
      share += c[m].weight;
      float w = c[m].weight * (1 - alpha) - prune;
      const bool owner = !owned && dist2 < config_.var_threshold_gen * c[m].variance;
      if (owner) {
        owned = true;
        w += alpha;
        const float k = alpha / w;
        c[m].mean[0] += k * d0, c[m].mean[1] += k * d1, c[m].mean[2] += k * d2;
        c[m].variance = std::clamp(c[m].variance + k * (dist2 - c[m].variance), config_.var_min, config_.var_max);
      }
      c[m].weight = w;
      if (owner)  // keep the order by weight
        for (int j = m; j > 0 && c[j].weight > c[j - 1].weight; --j) std::swap(c[j], c[j - 1]);
    }
    // Drop the components the prior has driven out, then renormalise.
    int kept = 0;
    for (int m = 0; m < used; ++m)
      if (c[m].weight > 0) c[kept++] = c[m], total += c[m].weight;
    used = kept;
    if (!owned) {  // a new component for this colour, replacing the weakest when full
      const bool full = used == kMaxComponents;
      const int slot = full ? kMaxComponents - 1 : used++;
      if (full) total -= c[slot].weight;
      c[slot] = {alpha, config_.var_init, {x[0], x[1], x[2]}};
      total += alpha;
      for (int j = slot; j > 0 && c[j].weight > c[j - 1].weight; --j) std::swap(c[j], c[j - 1]);
    }
    for (int m = 0; m < used; ++m) c[m].weight /= total;
    used_[i] = static_cast<std::uint8_t>(used);
    foreground.pixels[i] = background ? 0 : 255;
  }
}

}  // namespace sh

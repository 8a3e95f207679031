#pragma once
// The background model's kernel twins on a warm 640x480 model, for bench_segment (host
// time) and background_frames (AArch64 instruction counts): the synthetic B1 training
// sequence (a hand waving in front of a static scene); the model learns its first half at
// the app's starting rates, then the second half comes round in a cycle at the steady rate
// (at that rate the cycle is learnt only slowly: the hand stays mostly foreground).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/error.hpp"
#include "skin/background_gmm.hpp"
#include "synth/synth_source.hpp"

namespace sh::bench {

class BackgroundBench {
 public:
  using Update = void (*)(const std::uint8_t*, int, const simd::GmmStep&, float*, std::uint8_t*);

  // Renders `frames` frames (at least 2), then learns the first half.
  BackgroundBench(Update update, int frames) : update_(update) {
    synth::SynthOptions o;
    o.training_frames = frames;
    synth::SynthSource source(o.training());
    while (const StereoFrame* f = source.next()) frames_.push_back(f->left);
    if (frames_.size() < 2) throw Error("background bench: needs at least 2 frames");
    pixels_ = frames_.front().width * frames_.front().height;
    model_.assign(simd::gmm_model_size(pixels_), 0.0f);
    foreground_.resize(static_cast<std::size_t>(pixels_));
    const std::size_t half = frames_.size() / 2;
    for (std::size_t t = 0; t < half; ++t) apply(frames_[t], gmm_step(config_, static_cast<int>(t) + 1));
    frames_.erase(frames_.begin(), frames_.begin() + static_cast<std::ptrdiff_t>(half));
  }
  // The next frame at the steady rate (T frames seen).
  void frame() { apply(frames_[next_++ % frames_.size()], gmm_step(config_, config_.history)); }
  const std::vector<std::uint8_t>& foreground() const { return foreground_; }

 private:
  void apply(const ImageU8& f, const simd::GmmStep& step) {
    update_(f.pixels.data(), pixels_, step, model_.data(), foreground_.data());
  }
  Update update_;
  BackgroundGmmConfig config_;
  std::vector<ImageU8> frames_;
  int pixels_ = 0;
  std::vector<float> model_;
  std::vector<std::uint8_t> foreground_;
  std::size_t next_ = 0;
};

}  // namespace sh::bench

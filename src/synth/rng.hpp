#pragma once
#include <cstdint>

namespace sh::synth {

// Counter-based randomness: every value is a pure function of its key, so a frame renders
// to the same bytes whichever thread draws it and in whatever order.
constexpr std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
constexpr std::uint64_t key(std::uint64_t a, std::uint64_t b) {
  return mix(a ^ mix(b));
}
constexpr std::uint64_t key(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  return key(key(a, b), c);
}

// Uniform in [0, 1).
inline float uniform(std::uint64_t k) {
  return static_cast<float>(mix(k) >> 40) * (1.0f / 16777216.0f);
}
inline float uniform(std::uint64_t k, float lo, float hi) {
  return lo + (hi - lo) * uniform(k);
}

// Approximately standard normal: the sum of four 16-bit uniforms (Irwin-Hall), cheap
// enough for per-pixel sensor noise.
inline float gaussian(std::uint64_t k) {
  const std::uint64_t h = mix(k);
  const float s = static_cast<float>((h & 0xFFFF) + ((h >> 16) & 0xFFFF) + ((h >> 32) & 0xFFFF) + (h >> 48));
  return (s * (1.0f / 65536.0f) - 2.0f) * 1.7320508f;  // mean 2, variance 4/12
}

// A sequential stream for set-up work (scene layout, key poses).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  float uniform(float lo = 0.0f, float hi = 1.0f) { return synth::uniform(next(), lo, hi); }
  int below(int n) { return static_cast<int>(synth::uniform(next()) * static_cast<float>(n)) % n; }
  std::uint64_t next() { return key(state_, ++count_); }

 private:
  std::uint64_t state_;
  std::uint64_t count_ = 0;
};

}  // namespace sh::synth

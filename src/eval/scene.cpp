#include "eval/scene.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace sh {
namespace {

std::uint32_t hash(std::uint32_t x, std::uint32_t y, std::uint32_t seed) {
  std::uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ seed * 0xcb1ab31fu;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  return h ^ (h >> 15);
}

float lattice(int x, int y, std::uint32_t seed) {
  return static_cast<float>(hash(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), seed) & 0xffff) /
         65535.0f;
}

// Bilinear value noise, several octaves: continuous, so sub-pixel shifts are exact.
float texture(float x, float y, std::uint32_t seed) {
  float sum = 0, amplitude = 0.5f, scale = 1.0f / 2.0f;
  for (int octave = 0; octave < 4; ++octave) {
    const float u = x * scale, v = y * scale;
    const int iu = static_cast<int>(std::floor(u)), iv = static_cast<int>(std::floor(v));
    const float fu = u - iu, fv = v - iv;
    const float a = lattice(iu, iv, seed + octave), b = lattice(iu + 1, iv, seed + octave);
    const float c = lattice(iu, iv + 1, seed + octave), d = lattice(iu + 1, iv + 1, seed + octave);
    sum += amplitude * ((a * (1 - fu) + b * fu) * (1 - fv) + (c * (1 - fu) + d * fu) * fv);
    amplitude *= 0.5f;
    scale *= 0.5f;
  }
  return sum / 0.9375f;
}

struct Layer {
  float disparity;
  float cx, cy, rx, ry;  // centre and half extent, left-view pixels
  bool disc;
  float tint[3];
  bool contains(float x, float y) const {
    if (rx <= 0) return true;  // background
    const float u = (x - cx) / rx, v = (y - cy) / ry;
    return disc ? u * u + v * v <= 1.0f : std::abs(u) <= 1.0f && std::abs(v) <= 1.0f;
  }
};

}  // namespace

SyntheticScene make_layered_scene(int width, int height, std::uint32_t seed) {
  if (width < 64 || height < 48) throw Error("synthetic scene needs at least 64x48 pixels");
  const float w = static_cast<float>(width), h = static_cast<float>(height);
  const float unit = w / 640.0f;  // disparities scale with the image width
  // Front to back.
  const Layer layers[] = {
      {40.75f * unit, 0.62f * w, 0.45f * h, 0.16f * w, 0.16f * w, true, {1.0f, 0.8f, 0.7f}},
      {24.5f * unit, 0.35f * w, 0.55f * h, 0.18f * w, 0.25f * h, false, {0.7f, 0.9f, 1.0f}},
      {10.25f * unit, 0, 0, 0, 0, false, {0.9f, 1.0f, 0.8f}},
  };

  SyntheticScene s;
  s.left = ImageU8(width, height, 3);
  s.right = ImageU8(width, height, 3);
  s.disparity = ImageF32(width, height, 1);
  s.visible = ImageU8(width, height, 1);
  s.min_disparity = 0;
  s.num_disparities = std::max(16, static_cast<int>(std::ceil(48.0f * unit / 16.0f)) * 16);

  auto shade = [&](const Layer& l, int index, float x, float y, float gain, float offset, std::uint32_t noise_seed,
                   int px, int py, std::uint8_t* out) {
    const float t = texture(x, y, seed * 7u + static_cast<std::uint32_t>(index));
    for (int c = 0; c < 3; ++c) {
      const float noise = (lattice(px * 3 + c, py, noise_seed) - 0.5f) * 6.0f;
      const float v = gain * (30.0f + 200.0f * t * l.tint[c]) + offset + noise;
      out[c] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  };
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float fx = static_cast<float>(x), fy = static_cast<float>(y);
      int li = 0;
      while (li < 2 && !layers[li].contains(fx, fy)) ++li;
      const Layer& l = layers[li];
      shade(l, li, fx, fy, 1.0f, 0.0f, seed + 101u, x, y, s.left.row(y) + 3 * x);
      s.disparity.at(x, y) = l.disparity;
      // Seen by the right camera when no nearer layer covers the same right pixel.
      const float xr = fx - l.disparity;
      bool seen = xr >= 0;
      for (int n = 0; n < li && seen; ++n) seen = !layers[n].contains(xr + layers[n].disparity, fy);
      s.visible.at(x, y) = seen ? 255 : 0;

      int ri = 0;
      while (ri < 2 && !layers[ri].contains(fx + layers[ri].disparity, fy)) ++ri;
      const Layer& r = layers[ri];
      shade(r, ri, fx + r.disparity, fy, 0.85f, 12.0f, seed + 202u, x, y, s.right.row(y) + 3 * x);
    }
  return s;
}

}  // namespace sh

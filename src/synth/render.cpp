#include "synth/render.hpp"

#include <algorithm>
#include <cmath>

#include "synth/rng.hpp"

namespace sh::synth {
namespace {

using Eigen::Vector3f;

constexpr int kLutSize = 4096;
constexpr float kDepthMin = 200, kDepthMax = 2500;  // the active sensor's range (mm)

// One division instead of Eigen's three.
Vector3f unit(const Vector3f& v) {
  return v * (1.0f / std::sqrt(v.squaredNorm()));
}

float power(float x, int n) {  // by squaring
  float result = 1;
  while (n > 0) {
    if (n & 1) result *= x;
    n >>= 1;
    x *= x;
  }
  return result;
}

// About standard normal from the low 20 bits: the sum of four 5-bit uniforms.
float small_gaussian(std::uint32_t bits) {
  const int s = static_cast<int>((bits & 31) + ((bits >> 5) & 31) + ((bits >> 10) & 31) + ((bits >> 15) & 31));
  return (static_cast<float>(s) - 62.0f) * (1.0f / 18.47f);  // mean 4 * 15.5, sd sqrt(4 * 1023 / 12)
}

float lattice(std::uint64_t seed, int x, int y, int z) {
  const std::uint64_t h =
      key(seed, (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) | static_cast<std::uint32_t>(y),
          static_cast<std::uint32_t>(z));
  return static_cast<float>(h >> 40) * (2.0f / 16777216.0f) - 1.0f;
}

// Value noise in [-1, 1] over a unit lattice, smooth between its points.
float value_noise(std::uint64_t seed, const Vector3f& q) {
  const float fx = std::floor(q.x()), fy = std::floor(q.y()), fz = std::floor(q.z());
  const int x = static_cast<int>(fx), y = static_cast<int>(fy), z = static_cast<int>(fz);
  auto smooth = [](float t) { return t * t * (3 - 2 * t); };
  const float tx = smooth(q.x() - fx), ty = smooth(q.y() - fy), tz = smooth(q.z() - fz);
  float along_x[2][2];
  for (int j = 0; j < 2; ++j)
    for (int k = 0; k < 2; ++k) {
      const float a = lattice(seed, x, y + j, z + k);
      along_x[j][k] = a + tx * (lattice(seed, x + 1, y + j, z + k) - a);
    }
  const float near = along_x[0][0] + ty * (along_x[1][0] - along_x[0][0]);
  const float far = along_x[0][1] + ty * (along_x[1][1] - along_x[0][1]);
  return near + tz * (far - near);
}

// Skin's fine mottling (1.2 mm) over a coarser one (3 mm), at surface coordinates in mm.
float skin_pattern(std::uint64_t seed, const Vector3f& q) {
  return 0.6f * value_noise(seed, q * (1.0f / 1.2f)) + 0.4f * value_noise(seed + 1, q * (1.0f / 3.0f));
}

}  // namespace

float CameraResponse::encode(float linear) const {
  const float x = std::clamp(linear, 0.0f, 1.0f);
  return 255.0f * std::pow(x, 1.0f / gamma);
}

float active_depth_sigma(float depth_mm) {
  return 0.5f + 1.5e-6f * depth_mm * depth_mm;
}

Renderer::Renderer(const StereoRig& rig, const RenderOptions& options) : rig_(rig), options_(options) {
  for (View& v : views_) {
    v.z = ImageF32(rig.width, rig.height);
    v.normal = ImageF32(rig.width, rig.height, 3);
    v.radiance = ImageF32(rig.width, rig.height, 3);
    v.scratch = ImageF32(rig.width, rig.height, 3);
    v.part = ImageU8(rig.width, rig.height);
    v.shape.assign(static_cast<std::size_t>(rig.width) * rig.height, 0);
  }
}

void Renderer::cast(const FrameScene& scene, int camera) {
  View& view = views_[camera];
  const Vector3f origin(camera == 0 ? 0.0f : rig_.baseline_mm, 0, 0);
  const float cy = rig_.cy + (camera == 1 ? options_.misalign_px : 0.0f);
  const int w = rig_.width, h = rig_.height;
  std::fill(view.z.pixels.begin(), view.z.pixels.end(), scene.plane_z);
  for (std::size_t i = 0; i < view.shape.size(); ++i) {
    view.normal.pixels[3 * i] = 0;
    view.normal.pixels[3 * i + 1] = 0;
    view.normal.pixels[3 * i + 2] = -1;
    view.shape[i] = 0;
  }
  for (int k = 0; k < scene.shape_count; ++k) {
    const Shape& shape = scene.shapes[k];
    // Screen rectangle of the bounding box's corners; whole image if it reaches the camera.
    const Vector3f lo = shape.box_min - origin, hi = shape.box_max - origin;
    if (hi.z() < 1) continue;
    int x0 = 0, x1 = w - 1, y0 = 0, y1 = h - 1;
    if (lo.z() > 1) {
      float u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
      for (const float z : {lo.z(), hi.z()})
        for (const float x : {lo.x(), hi.x()})
          for (const float y : {lo.y(), hi.y()}) {
            u0 = std::min(u0, x / z);
            u1 = std::max(u1, x / z);
            v0 = std::min(v0, y / z);
            v1 = std::max(v1, y / z);
          }
      x0 = std::max(0, static_cast<int>(std::floor(rig_.cx + rig_.fx * u0)));
      x1 = std::min(w - 1, static_cast<int>(std::ceil(rig_.cx + rig_.fx * u1)));
      y0 = std::max(0, static_cast<int>(std::floor(cy + rig_.fy * v0)));
      y1 = std::min(h - 1, static_cast<int>(std::ceil(cy + rig_.fy * v1)));
    }
    const float inv_fx = 1.0f / rig_.fx;
    for (int y = y0; y <= y1; ++y) {
      const float ray_y = (y - cy) / rig_.fy;
      float* z = view.z.row(y);
      float* n = view.normal.row(y);
      std::uint8_t* id = view.shape.data() + static_cast<std::size_t>(y) * w;
      for (int x = x0; x <= x1; ++x) {
        const Vector3f ray((x - rig_.cx) * inv_fx, ray_y, 1.0f);  // s = depth
        Vector3f normal;
        const float s = shape.kind == Shape::Kind::capsule ? hit_capsule(origin, ray, shape.capsule, &normal)
                                                           : hit_ellipsoid(origin, ray, shape.ellipsoid, &normal);
        if (s < z[x]) {
          z[x] = s;
          n[3 * x] = normal.x();
          n[3 * x + 1] = normal.y();
          n[3 * x + 2] = normal.z();
          id[x] = static_cast<std::uint8_t>(k + 1);
        }
      }
    }
  }
}

void Renderer::shade(const FrameScene& scene, int camera) {
  View& view = views_[camera];
  const Vector3f origin(camera == 0 ? 0.0f : rig_.baseline_mm, 0, 0);
  const float cy = rig_.cy + (camera == 1 ? options_.misalign_px : 0.0f);
  const Light& light = scene.light;
  const float inv_fx = 1.0f / rig_.fx;
  for (int y = 0; y < rig_.height; ++y) {
    const float ray_y = (y - cy) / rig_.fy;
    for (int x = 0; x < rig_.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * rig_.width + x;
      const float z = view.z.pixels[i];
      const Vector3f p = origin + z * Vector3f((x - rig_.cx) * inv_fx, ray_y, 1.0f);
      const Vector3f n(view.normal.pixels[3 * i], view.normal.pixels[3 * i + 1], view.normal.pixels[3 * i + 2]);
      Vector3f albedo;
      float specular;
      int shininess;
      Part part;
      if (view.shape[i] == 0) {
        albedo = scene.backdrop->albedo(p.x(), p.y(), scene.backdrop_frame);
        specular = scene.plane_specular;
        shininess = scene.plane_shininess;
        part = Part::background;
      } else {
        const Shape& shape = scene.shapes[view.shape[i] - 1];
        const Material& m = scene.materials[shape.material];
        albedo = m.albedo;
        specular = m.specular;
        shininess = m.shininess;
        part = m.part;
        if (m.texture > 0) albedo *= 1.0f + m.texture * skin_pattern(scene.texture_seed, shape.surface.local(p));
        if (part == Part::forearm && (p - scene.wrist).dot(scene.forearm_direction) < 0) part = Part::hand;
      }
      const Vector3f to_light = unit(light.position - p);
      const float diffuse = std::max(0.0f, n.dot(to_light));
      float lobe = 0;
      if (specular > 0 && diffuse > 0) {
        const float nh = n.dot(unit(to_light + unit(origin - p)));
        // Below nh = 1 - 7 / shininess the lobe is under 0.1 % of its peak.
        if (nh > 1 - 7.0f / shininess) lobe = specular * power(nh, shininess);
      }
      const Vector3f c =
          light.intensity * ((light.ambient + light.diffuse * diffuse) * albedo + Vector3f::Constant(lobe));
      float* out = view.radiance.pixels.data() + 3 * i;
      out[0] = c.x();
      out[1] = c.y();
      out[2] = c.z();
      view.part.pixels[i] = static_cast<std::uint8_t>(part);
    }
  }
}

void Renderer::blur(View& v) {
  const int w = rig_.width, h = rig_.height;
  for (int y = 0; y < h; ++y) {  // rows into scratch
    const float* in = v.radiance.row(y);
    float* out = v.scratch.row(y);
    for (int x = 0; x < w; ++x) {
      const int l = std::max(0, x - 1), r = std::min(w - 1, x + 1);
      for (int c = 0; c < 3; ++c) out[3 * x + c] = 0.25f * (in[3 * l + c] + 2 * in[3 * x + c] + in[3 * r + c]);
    }
  }
  for (int y = 0; y < h; ++y) {  // columns back
    const float* up = v.scratch.row(std::max(0, y - 1));
    const float* mid = v.scratch.row(y);
    const float* down = v.scratch.row(std::min(h - 1, y + 1));
    float* out = v.radiance.row(y);
    for (int i = 0; i < 3 * w; ++i) out[i] = 0.25f * (up[i] + 2 * mid[i] + down[i]);
  }
}

void Renderer::expose(const View& v, const CameraResponse& response, std::uint64_t seed, ImageU8& out) const {
  // The response curve per channel as a table over [0, 1] of gain * radiance + offset.
  std::array<float, kLutSize + 1> lut, sigma;
  for (int k = 0; k <= kLutSize; ++k) {
    lut[k] = response.encode(static_cast<float>(k) / kLutSize);
    sigma[k] = options_.noise ? std::sqrt(response.read_noise * response.read_noise + response.shot_noise * lut[k]) : 0;
  }
  const std::size_t n = static_cast<std::size_t>(rig_.width) * rig_.height;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t bits = mix(key(seed, i));  // 20 bits of noise per channel
    for (int c = 0; c < 3; ++c) {
      const float x = std::clamp(response.gain[c] * v.radiance.pixels[3 * i + c] + response.offset, 0.0f, 1.0f);
      const int k = static_cast<int>(x * kLutSize + 0.5f);
      float value = lut[k];
      if (options_.noise) value += sigma[k] * small_gaussian(static_cast<std::uint32_t>(bits));
      out.pixels[3 * i + c] = static_cast<std::uint8_t>(std::clamp(value + 0.5f, 0.0f, 255.0f));
      bits >>= 20;
    }
  }
}

void Renderer::active_depth(std::uint64_t seed, ImageU16& out) const {
  const View& v = views_[0];
  const int w = rig_.width, h = rig_.height;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const float z = v.z.pixels[i];
      // Readings drop out at silhouette edges (the pattern breaks up), at grazing angles
      // and out of range.
      float edge = 0;
      auto differs = [&](int d) {
        const float* up = v.z.row(std::max(0, y - d));
        const float* down = v.z.row(std::min(h - 1, y + d));
        const float* row = v.z.row(y);
        return std::max({std::abs(row[std::max(0, x - d)] - z), std::abs(row[std::min(w - 1, x + d)] - z),
                         std::abs(up[x] - z), std::abs(down[x] - z)}) > 15.0f;
      };
      if (differs(1))
        edge = 0.7f;
      else if (differs(2))
        edge = 0.3f;
      const Vector3f ray((x - rig_.cx) / rig_.fx, (y - rig_.cy) / rig_.fy, 1.0f);
      const Vector3f n(v.normal.pixels[3 * i], v.normal.pixels[3 * i + 1], v.normal.pixels[3 * i + 2]);
      const float facing = -n.dot(ray.normalized());
      const float drop = std::max(edge, facing < 0.25f ? 0.8f : 0.0f);
      if (z < kDepthMin || z > kDepthMax || uniform(key(seed, i, 1)) < drop) {
        out.pixels[i] = 0;
        continue;
      }
      const float noisy = options_.noise ? z + active_depth_sigma(z) * gaussian(key(seed, i, 2)) : z;
      out.pixels[i] = static_cast<std::uint16_t>(std::lround(noisy));
    }
}

void Renderer::render(const FrameScene& scene, const CameraResponse& left, const CameraResponse& right,
                      std::uint64_t noise_seed, RenderedFrame& out) {
  for (int camera = 0; camera < 2; ++camera) {
    cast(scene, camera);
    shade(scene, camera);
    if (options_.blur) blur(views_[camera]);
  }
  expose(views_[0], left, key(noise_seed, 0xC0), out.left);
  expose(views_[1], right, key(noise_seed, 0xC1), out.right);
  active_depth(key(noise_seed, 0xDE), out.depth_mm);
  const View& v = views_[0];
  for (std::size_t i = 0; i < v.part.pixels.size(); ++i) {
    out.disparity.pixels[i] = rig_.disparity(v.z.pixels[i]);
    out.parts.pixels[i] = v.part.pixels[i];
    out.mask.pixels[i] = v.part.pixels[i] == static_cast<std::uint8_t>(Part::hand) ? 255 : 0;
  }
}

void Renderer::account(BufferList& buffers) const {
  std::size_t bytes = 0;
  for (const View& v : views_)
    bytes += heap_bytes(v.z) + heap_bytes(v.normal) + heap_bytes(v.radiance) + heap_bytes(v.scratch) +
             heap_bytes(v.part) + heap_bytes(v.shape);
  buffers.add("renderer's views", bytes);
}

}  // namespace sh::synth

#include "synth/scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "synth/rng.hpp"

namespace sh::synth {
namespace {

using Eigen::Matrix3f;
using Eigen::Vector3f;

float smooth(float t) {
  return t * t * (3 - 2 * t);
}

// Value noise on an integer lattice, smoothly interpolated; about [0, 1].
float value_noise(std::uint64_t seed, float x, float y) {
  const float fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  auto at = [&](std::int64_t i, std::int64_t j) {
    return uniform(key(seed, static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(j)));
  };
  const float u = smooth(x - fx), v = smooth(y - fy);
  const float top = at(ix, iy) + u * (at(ix + 1, iy) - at(ix, iy));
  const float bottom = at(ix, iy + 1) + u * (at(ix + 1, iy + 1) - at(ix, iy + 1));
  return top + v * (bottom - top);
}

float fbm(std::uint64_t seed, float x, float y, int octaves) {
  float sum = 0, amplitude = 0.5f, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * value_noise(seed + o, x, y);
    norm += amplitude;
    amplitude *= 0.5f;
    x *= 2.03f;
    y *= 2.03f;
  }
  return sum / norm;
}

// A texture covering what either camera sees of the plane z = plane_z, with a margin.
Texture make_texture(const StereoRig& rig, float plane_z, float margin_mm) {
  Texture t;
  t.mm_per_texel = std::max(0.5f, 0.8f * plane_z / rig.fx);
  t.x0 = -rig.cx / rig.fx * plane_z - margin_mm;
  t.y0 = -rig.cy / rig.fy * plane_z - margin_mm;
  const float x1 = (rig.width - rig.cx) / rig.fx * plane_z + rig.baseline_mm + margin_mm;
  const float y1 = (rig.height - rig.cy) / rig.fy * plane_z + margin_mm;
  t.width = static_cast<int>((x1 - t.x0) / t.mm_per_texel) + 2;
  t.height = static_cast<int>((y1 - t.y0) / t.mm_per_texel) + 2;
  t.rgb.assign(static_cast<std::size_t>(t.width) * t.height * 3, 0.0f);
  return t;
}

template <typename F>
void fill(Texture& t, F&& colour) {
  for (int y = 0; y < t.height; ++y)
    for (int x = 0; x < t.width; ++x) {
      const Vector3f c = colour(t.x0 + x * t.mm_per_texel, t.y0 + y * t.mm_per_texel);
      float* p = &t.rgb[(static_cast<std::size_t>(y) * t.width + x) * 3];
      p[0] = c.x();
      p[1] = c.y();
      p[2] = c.z();
    }
}

// Paints a disc-like blob whose rim follows `rim(angle)` (1 = radius).
template <typename Rim>
void paint_blob(Texture& t, float cx, float cy, float radius, const Vector3f& colour, Rim&& rim) {
  const int x0 = std::max(0, static_cast<int>((cx - radius - t.x0) / t.mm_per_texel));
  const int x1 = std::min(t.width - 1, static_cast<int>((cx + radius - t.x0) / t.mm_per_texel) + 1);
  const int y0 = std::max(0, static_cast<int>((cy - radius - t.y0) / t.mm_per_texel));
  const int y1 = std::min(t.height - 1, static_cast<int>((cy + radius - t.y0) / t.mm_per_texel) + 1);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const float dx = t.x0 + x * t.mm_per_texel - cx, dy = t.y0 + y * t.mm_per_texel - cy;
      const float r = std::sqrt(dx * dx + dy * dy) / radius;
      const float edge = rim(std::atan2(dy, dx));
      if (r > edge) continue;
      float* p = &t.rgb[(static_cast<std::size_t>(y) * t.width + x) * 3];
      const float shade = 0.75f + 0.25f * r / edge;  // darker towards the centre
      p[0] = colour.x() * shade;
      p[1] = colour.y() * shade;
      p[2] = colour.z() * shade;
    }
}

void paint_rect(Texture& t, float x0, float y0, float x1, float y1, const Vector3f& c) {
  for (int y = std::max(0, static_cast<int>((y0 - t.y0) / t.mm_per_texel));
       y < std::min(t.height, static_cast<int>((y1 - t.y0) / t.mm_per_texel)); ++y)
    for (int x = std::max(0, static_cast<int>((x0 - t.x0) / t.mm_per_texel));
         x < std::min(t.width, static_cast<int>((x1 - t.x0) / t.mm_per_texel)); ++x) {
      float* p = &t.rgb[(static_cast<std::size_t>(y) * t.width + x) * 3];
      p[0] = c.x();
      p[1] = c.y();
      p[2] = c.z();
    }
}

// B1: printed cloth like the real STB scene: dense flowers in pinks, reds, purples and
// skin-like salmon, and a purple band with white dots.
void paint_floral(Texture& t, Random& rng, std::uint64_t seed) {
  fill(t, [&](float x, float y) -> Vector3f {
    const float n = fbm(seed, x / 40, y / 40, 3);
    return Vector3f(0.85f, 0.80f, 0.84f) * (0.85f + 0.3f * n);
  });
  const Vector3f palette[] = {{0.85f, 0.35f, 0.55f}, {0.70f, 0.18f, 0.42f}, {0.55f, 0.40f, 0.78f},
                              {0.80f, 0.20f, 0.22f}, {0.86f, 0.55f, 0.44f}, {0.22f, 0.30f, 0.20f},
                              {0.90f, 0.62f, 0.52f}};
  const float area = t.width * t.height * t.mm_per_texel * t.mm_per_texel;
  const int flowers = static_cast<int>(area / 300.0f);
  for (int i = 0; i < flowers; ++i) {
    const float cx = t.x0 + rng.uniform() * t.width * t.mm_per_texel;
    const float cy = t.y0 + rng.uniform() * t.height * t.mm_per_texel;
    const float radius = rng.uniform(4, 16);
    const float phase = rng.uniform(0, 6.283f);
    const int petals = 4 + rng.below(3);
    const Vector3f c = palette[rng.below(7)] * rng.uniform(0.8f, 1.1f);
    paint_blob(t, cx, cy, radius, c, [=](float a) { return 0.7f + 0.3f * std::cos(petals * a + phase); });
  }
  const float band0 = t.x0 + 0.18f * t.width * t.mm_per_texel, band1 = band0 + 180;
  paint_rect(t, band0, t.y0, band1, t.y0 + t.height * t.mm_per_texel, {0.58f, 0.45f, 0.80f});
  for (float y = t.y0; y < t.y0 + t.height * t.mm_per_texel; y += 30)
    for (float x = band0 + 15; x < band1 - 10; x += 30)
      paint_blob(t, x + (static_cast<int>(y / 30) % 2) * 15, y, 6, {0.92f, 0.90f, 0.95f}, [](float) { return 1.0f; });
}

void paint_slide(Texture& t, Random& rng, std::uint64_t seed) {
  const Vector3f accent(rng.uniform(0.1f, 0.8f), rng.uniform(0.1f, 0.6f), rng.uniform(0.3f, 0.9f));
  fill(t, [](float, float) -> Vector3f { return Vector3f(0.92f, 0.92f, 0.90f); });
  const float w = t.width * t.mm_per_texel, h = t.height * t.mm_per_texel;
  paint_rect(t, t.x0, t.y0, t.x0 + w, t.y0 + 0.15f * h, accent);
  for (int line = 0; line < 8; ++line) {  // text: runs of dark words
    const float y = t.y0 + (0.22f + 0.07f * line) * h;
    float x = t.x0 + 0.06f * w;
    const float end = t.x0 + rng.uniform(0.35f, 0.55f) * w;
    while (x < end) {
      const float word = rng.uniform(20, 70);
      paint_rect(t, x, y, x + word, y + 0.03f * h, {0.12f, 0.12f, 0.15f});
      x += word + 15;
    }
  }
  const float px = t.x0 + 0.6f * w, py = t.y0 + 0.25f * h;  // a picture
  for (int y = 0; y < t.height; ++y)
    for (int x = 0; x < t.width; ++x) {
      const float X = t.x0 + x * t.mm_per_texel, Y = t.y0 + y * t.mm_per_texel;
      if (X < px || X > px + 0.33f * w || Y < py || Y > py + 0.6f * h) continue;
      float* p = &t.rgb[(static_cast<std::size_t>(y) * t.width + x) * 3];
      p[0] = fbm(seed, X / 60, Y / 60, 4);
      p[1] = fbm(seed + 9, X / 60, Y / 60, 4);
      p[2] = fbm(seed + 17, X / 60, Y / 60, 4);
    }
}

}  // namespace

Vector3f Texture::sample(float x_mm, float y_mm) const {
  float fx = (x_mm - x0) / mm_per_texel, fy = (y_mm - y0) / mm_per_texel;
  fx = std::clamp(fx, 0.0f, static_cast<float>(width - 2));
  fy = std::clamp(fy, 0.0f, static_cast<float>(height - 2));
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  const float u = fx - ix, v = fy - iy;
  const float* p = &rgb[(static_cast<std::size_t>(iy) * width + ix) * 3];
  const float* q = p + static_cast<std::size_t>(width) * 3;
  Vector3f c;
  for (int k = 0; k < 3; ++k) {
    const float top = p[k] + u * (p[k + 3] - p[k]), bottom = q[k] + u * (q[k + 3] - q[k]);
    c[k] = top + v * (bottom - top);
  }
  return c;
}

Background parse_background(const std::string& name) {
  if (name.size() == 2 && (name[0] == 'B' || name[0] == 'b') && name[1] >= '1' && name[1] <= '6')
    return static_cast<Background>(name[1] - '0');
  throw Error("unknown background '" + name + "': expected B1, B2, B3, B4, B5 or B6");
}

std::string to_string(Background b) {
  std::string name = "B";
  name += static_cast<char>('0' + static_cast<int>(b));
  return name;
}

int FrameScene::add_material(const Material& m) {
  if (material_count == kMaxMaterials) throw Error("synthetic scene: too many materials");
  materials[material_count] = m;
  return material_count++;
}

void FrameScene::add_capsule(const Capsule& c, int material, const SurfaceFrame& surface) {
  if (shape_count == kMaxShapes) throw Error("synthetic scene: too many shapes");
  Shape& s = shapes[shape_count++];
  s.kind = Shape::Kind::capsule;
  s.capsule = c;
  s.material = static_cast<std::uint8_t>(material);
  s.surface = surface;
  s.box_min = (c.a.array() - c.ra).min(c.b.array() - c.rb);
  s.box_max = (c.a.array() + c.ra).max(c.b.array() + c.rb);
}

void FrameScene::add_ellipsoid(const Vector3f& centre, const Matrix3f& rotation, const Vector3f& half_axes,
                               int material, const SurfaceFrame& surface) {
  if (shape_count == kMaxShapes) throw Error("synthetic scene: too many shapes");
  Shape& s = shapes[shape_count++];
  s.kind = Shape::Kind::ellipsoid;
  s.ellipsoid = {centre, half_axes.cwiseInverse().asDiagonal() * rotation.transpose()};
  s.material = static_cast<std::uint8_t>(material);
  s.surface = surface;
  // Half extent along each axis of the rotated ellipsoid.
  const Vector3f extent = (rotation * half_axes.asDiagonal()).rowwise().norm();
  s.box_min = centre - extent;
  s.box_max = centre + extent;
}

Backdrop::Backdrop(Background kind, const StereoRig& rig, float plane_z, std::uint64_t seed, bool is_static)
    : kind_(kind), static_(is_static), seed_(seed), base_(make_texture(rig, plane_z, 0.1f * plane_z)) {
  Random rng(key(seed, 0xBAC));
  switch (kind) {
    case Background::b1: paint_floral(base_, rng, seed); break;
    case Background::b2:  // a far, plain wall
      fill(base_, [&](float x, float y) -> Vector3f {
        return Vector3f(0.50f, 0.49f, 0.46f) * (0.97f + 0.06f * fbm(seed, x / 400, y / 400, 2));
      });
      break;
    case Background::b3:  // a glossy laminate board with grain and a few notes pinned on
      fill(base_, [&](float x, float y) -> Vector3f {
        const float grain = fbm(seed, x / 300, y / 12, 4);
        return Vector3f(0.42f, 0.30f, 0.20f) * (0.7f + 0.6f * grain);
      });
      for (int i = 0; i < 8; ++i) {
        const float x = base_.x0 + rng.uniform() * base_.width * base_.mm_per_texel;
        const float y = base_.y0 + rng.uniform() * base_.height * base_.mm_per_texel;
        paint_rect(base_, x, y, x + rng.uniform(60, 160), y + rng.uniform(60, 160),
                   {rng.uniform(0.5f, 0.95f), rng.uniform(0.5f, 0.95f), rng.uniform(0.3f, 0.9f)});
      }
      break;
    case Background::b4: {  // a wall with a projection screen showing slides
      fill(base_, [&](float x, float y) -> Vector3f {
        return Vector3f(0.62f, 0.60f, 0.55f) * (0.9f + 0.2f * fbm(seed, x / 150, y / 150, 3));
      });
      const float w = base_.width * base_.mm_per_texel, h = base_.height * base_.mm_per_texel;
      screen_[0] = base_.x0 + 0.25f * w;
      screen_[1] = base_.y0 + 0.08f * h;
      screen_[2] = base_.x0 + 0.95f * w;
      screen_[3] = base_.y0 + 0.75f * h;
      for (int i = 0; i < 4; ++i) {
        Texture slide;
        slide.mm_per_texel = base_.mm_per_texel;
        slide.x0 = screen_[0];
        slide.y0 = screen_[1];
        slide.width = static_cast<int>((screen_[2] - screen_[0]) / slide.mm_per_texel) + 2;
        slide.height = static_cast<int>((screen_[3] - screen_[1]) / slide.mm_per_texel) + 2;
        slide.rgb.assign(static_cast<std::size_t>(slide.width) * slide.height * 3, 0.0f);
        paint_slide(slide, rng, key(seed, 0x511DE, i));
        slides_.push_back(std::move(slide));
      }
      break;
    }
    case Background::b5:  // a large screen playing something colourful
      fill(base_, [&](float x, float y) -> Vector3f {
        return Vector3f(fbm(seed, x / 90, y / 90, 4), fbm(seed + 5, x / 90, y / 90, 4),
                        fbm(seed + 11, x / 90, y / 90, 4)) *
               0.9f;
      });
      break;
    case Background::b6:  // a corridor wall far behind, people pass in front of it
      fill(base_, [&](float x, float y) -> Vector3f {
        const float door = std::fmod(std::abs(x) + 10000.0f, 1400.0f) < 500.0f ? 0.75f : 1.0f;
        return Vector3f(0.70f, 0.70f, 0.68f) * door * (0.92f + 0.16f * fbm(seed, x / 200, y / 200, 3));
      });
      break;
  }
}

void Backdrop::animate(int frame, FrameScene::BackdropFrame& out) const {
  if (static_) frame = 0;
  const float t = static_cast<float>(frame);
  out = {};
  if (kind_ == Background::b4) {
    constexpr int kSlideFrames = 60, kFade = 8;
    const int n = static_cast<int>(slides_.size());
    out.slide = (frame / kSlideFrames) % n;
    out.next_slide = (out.slide + 1) % n;
    const int into = frame % kSlideFrames;
    out.fade = into < kSlideFrames - kFade ? 0.0f : static_cast<float>(into - (kSlideFrames - kFade) + 1) / (kFade + 1);
  }
  if (kind_ == Background::b5) {
    out.scroll_x = 4.0f * t;
    out.scroll_y = 30.0f * std::sin(0.05f * t);
    out.blob_count = 5;
    for (int i = 0; i < out.blob_count; ++i) {  // bright shapes moving over the picture
      const std::uint64_t k = key(seed_, 0xB5, i);
      const float bx = uniform(k, -500, 500) + 400 * std::sin(uniform(k + 1, 0.02f, 0.06f) * t + uniform(k + 2, 0, 6));
      const float by = uniform(k + 3, -300, 300) + 250 * std::cos(uniform(k + 4, 0.02f, 0.05f) * t);
      out.blobs[i] = {bx, by, uniform(k + 5, 60, 160), {uniform(k + 6), uniform(k + 7), uniform(k + 8)}};
    }
  }
}

Vector3f Backdrop::albedo(float x, float y, const FrameScene::BackdropFrame& f) const {
  switch (kind_) {
    case Background::b4:
      if (x >= screen_[0] && x < screen_[2] && y >= screen_[1] && y < screen_[3]) {
        const Vector3f c = slides_[f.slide].sample(x, y);
        return f.fade == 0 ? c : Vector3f(c + f.fade * (slides_[f.next_slide].sample(x, y) - c));
      }
      return base_.sample(x, y);
    case Background::b5: {
      const float span = 0.8f * base_.width * base_.mm_per_texel;
      Vector3f c = base_.sample(base_.x0 + std::fmod(x - base_.x0 + f.scroll_x, span), y + f.scroll_y);
      for (int i = 0; i < f.blob_count; ++i) {
        const auto& b = f.blobs[i];
        const float d2 = (x - b.x) * (x - b.x) + (y - b.y) * (y - b.y);
        if (d2 < b.radius * b.radius)
          c = Vector3f(b.rgb[0], b.rgb[1], b.rgb[2]) * (1.0f - 0.3f * std::sqrt(d2) / b.radius);
      }
      return c;
    }
    default: return base_.sample(x, y);
  }
}

namespace {

float plane_depth(Background b, Random& rng) {
  switch (b) {
    case Background::b1: return rng.uniform(1250, 1450);
    case Background::b2: return rng.uniform(3300, 3800);
    case Background::b3: return rng.uniform(1200, 1400);
    case Background::b4: return rng.uniform(2000, 2400);
    case Background::b5: return rng.uniform(1500, 1800);
    case Background::b6: return rng.uniform(3300, 3800);
  }
  return 2000;
}

}  // namespace

SceneModel::SceneModel(const SceneOptions& options, const StereoRig& rig)
    : options_(options),
      plane_z_([&] {
        Random r(key(options.seed, static_cast<std::uint64_t>(options.background), 0x2));
        return plane_depth(options.background, r);
      }()),
      backdrop_(options.background, rig, plane_z_, key(options.seed, static_cast<std::uint64_t>(options.background)),
                options.is_static) {
  texture_seed_ = key(options.seed, static_cast<std::uint64_t>(options.background), 0x5417);
  Random rng(key(options.seed, static_cast<std::uint64_t>(options.background), 0x5CE));
  // Indoor light: much of it diffuse, a lamp above and to the side. B2 is the dark scene,
  // B3's lamp puts its highlight on the glossy board in view.
  light_ = {Vector3f(rng.uniform(-500, -200), rng.uniform(-700, -400), rng.uniform(-300, 0)), rng.uniform(0.9f, 1.1f),
            0.5f, 0.7f};
  if (options.background == Background::b2) {
    light_.intensity *= 0.55f;
    light_.ambient = 0.35f;
  }
  if (options.background == Background::b3)
    light_.position = Vector3f(rng.uniform(100, 300), rng.uniform(-350, -200), rng.uniform(-100, 100));
  // Skin tones from fair to dark; each session has its own.
  const float tone = rng.uniform();
  skin_ = Vector3f(0.80f, 0.58f, 0.47f) + tone * Vector3f(-0.38f, -0.32f, -0.28f);
  skin_ = skin_.cwiseProduct(Vector3f(rng.uniform(0.95f, 1.05f), rng.uniform(0.95f, 1.05f), rng.uniform(0.95f, 1.05f)));
  const float dark = rng.uniform(0.03f, 0.08f);
  // The sleeve is the user's jacket's, as in STB.
  jacket_ = Vector3f(dark, dark, dark * rng.uniform(1.0f, 1.4f));
  hair_ = Vector3f(0.04f, 0.03f, 0.03f) * rng.uniform(0.8f, 2.0f);
  // The user sits behind the hand, the face at one side of the view (as in STB).
  const float hz = rng.uniform(950, 1100);
  const float u = rig.width * rng.uniform(0.08f, 0.2f), v = rig.height * rng.uniform(0.35f, 0.5f);
  head_ = Vector3f((u - rig.cx) / rig.fx * hz, (v - rig.cy) / rig.fy * hz, hz);
  if (options.side == Handedness::right) head_.x() = ((rig.width - u) - rig.cx) / rig.fx * hz + rig.baseline_mm;
  if (options.background == Background::b6) {
    walker_count_ = 2;
    for (int i = 0; i < walker_count_; ++i) {
      Walker& w = walkers_[i];
      w.z = rng.uniform(1900, 2800);
      w.speed = rng.uniform(20, 45) * (i % 2 ? -1.0f : 1.0f);
      w.x0 = rng.uniform(-1500, 1500);
      w.phase = rng.uniform(0, 6.28f);
      w.skin = Vector3f(0.75f, 0.55f, 0.45f) + rng.uniform() * Vector3f(-0.35f, -0.3f, -0.25f);
      w.shirt = Vector3f(rng.uniform(0.1f, 0.9f), rng.uniform(0.1f, 0.9f), rng.uniform(0.1f, 0.9f));
    }
  }
}

void SceneModel::compose(const HandGeometry& hand, int frame, float skin_shift, FrameScene& out) const {
  out.shape_count = 0;
  out.material_count = 0;
  out.frame = frame;
  out.texture_seed = texture_seed_;
  out.light = light_;
  out.plane_z = plane_z_;
  out.plane_specular = options_.background == Background::b3 ? 0.9f : 0.0f;  // the others are matte
  out.plane_shininess = 40;
  out.backdrop = &backdrop_;
  backdrop_.animate(frame, out.backdrop_frame);
  const Vector3f skin = skin_ * (1.0f + skin_shift);
  const int hand_m = out.add_material({skin, 0.12f, 18, Part::hand, options_.skin_texture});
  const int arm_m = out.add_material({skin, 0.12f, 18, Part::forearm, options_.skin_texture});
  for (int i = 0; i < HandGeometry::kCapsules; ++i)
    out.add_capsule(hand.capsules[i], hand.parts[i] == HandPart::forearm ? arm_m : hand_m, hand.surfaces[i]);
  out.add_ellipsoid(hand.palm_centre, hand.palm_rotation, hand.palm_axes, hand_m, hand.palm_surface);
  out.wrist = hand.wrist;
  out.forearm_direction = hand.forearm_direction;
  if (options_.sleeve) {
    const Capsule& arm = hand.capsules[HandGeometry::kCapsules - 1];
    const Vector3f start = hand.wrist + 0.6f * arm.ra * hand.forearm_direction;
    out.add_capsule({start, arm.b, arm.ra + 4, arm.rb + 8}, out.add_material({jacket_, 0.05f, 8, Part::sleeve}));
  }
  // The user's head, hair, neck and shoulders.
  const int face_m = out.add_material({skin_ * 0.97f, 0.15f, 14, Part::face});
  const int hair_m = out.add_material({hair_, 0.2f, 10, Part::person});
  const int jacket_m = out.add_material({jacket_, 0.04f, 6, Part::person});
  const float sway = 8.0f * std::sin(0.03f * (options_.is_static ? 0 : frame));
  const Vector3f head = head_ + Vector3f(sway, 0, 0);
  const Matrix3f I = Matrix3f::Identity();
  out.add_ellipsoid(head, I, {72, 95, 85}, face_m);
  out.add_ellipsoid(head + Vector3f(0, -42, 14), I, {78, 68, 86}, hair_m);
  out.add_capsule({head + Vector3f(0, 70, 15), head + Vector3f(0, 150, 25), 45, 50}, face_m);
  const float side = options_.side == Handedness::left ? 1.0f : -1.0f;
  out.add_ellipsoid(head + Vector3f(side * 60, 330, 70), I, {230, 210, 120}, jacket_m);
  for (int i = 0; i < walker_count_; ++i) {
    const Walker& w = walkers_[i];
    const float t = static_cast<float>(options_.is_static ? 0 : frame);
    const float x = std::fmod(w.x0 + w.speed * t + 30000.0f, 3600.0f) - 1800.0f;
    const float step = 0.35f * std::sin(w.phase + 0.12f * std::abs(w.speed) / 30.0f * t);
    const Vector3f h(x, -150, w.z);
    const int skin_m = out.add_material({w.skin, 0.1f, 12, Part::person});
    const int shirt_m = out.add_material({w.shirt, 0.03f, 6, Part::person});
    out.add_ellipsoid(h, I, {70, 90, 80}, skin_m);
    out.add_ellipsoid(h + Vector3f(0, 380, 0), I, {190, 300, 110}, shirt_m);
    for (float leg : {-1.0f, 1.0f})
      out.add_capsule({h + Vector3f(leg * 80, 650, 0), h + Vector3f(leg * (80 + 300 * step), 1500, 0), 70, 55},
                      shirt_m);
  }
}

}  // namespace sh::synth

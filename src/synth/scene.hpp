#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/buffer_list.hpp"
#include "input/rig.hpp"
#include "synth/hand.hpp"
#include "synth/raycast.hpp"

namespace sh::synth {

// What each pixel shows; the GT hand mask is Part::hand.
enum class Part : std::uint8_t { background, hand, forearm, sleeve, face, person };

struct Material {
  Eigen::Vector3f albedo;
  float specular = 0;  // white Blinn-Phong lobe
  int shininess = 1;   // Blinn-Phong exponent
  Part part = Part::background;
  float texture = 0;  // the skin's solid texture: relative albedo variation (0: plain)
};

struct Shape {
  enum class Kind : std::uint8_t { capsule, ellipsoid } kind;
  Capsule capsule;
  Ellipsoid ellipsoid;
  std::uint8_t material;
  Eigen::Vector3f box_min, box_max;  // axis-aligned bounds (mm)
  SurfaceFrame surface;              // the texture's coordinates
};

struct Light {
  Eigen::Vector3f position;  // a point light without fall-off (a lamp in the room)
  float intensity, ambient, diffuse;
};

// An RGB image in linear albedo, laid over a rectangle of the background plane.
struct Texture {
  int width = 0, height = 0;
  float x0 = 0, y0 = 0, mm_per_texel = 1;  // plane coordinates of texel (0, 0)
  std::vector<float> rgb;
  Eigen::Vector3f sample(float x_mm, float y_mm) const;  // bilinear, clamped at the edges
};

// The STB backgrounds (paper, Table I) and the training scene's static variant.
enum class Background : int { b1 = 1, b2, b3, b4, b5, b6 };
Background parse_background(const std::string& name);  // "B1".."B6"; throws sh::Error
std::string to_string(Background b);

// Everything one frame needs for rendering, in a fixed-size record.
class Backdrop;

struct FrameScene {
  static constexpr int kMaxShapes = 48, kMaxMaterials = 16;
  std::array<Shape, kMaxShapes> shapes;
  int shape_count = 0;
  std::array<Material, kMaxMaterials> materials;
  int material_count = 0;
  Light light;
  float plane_z = 0;  // the background plane z = plane_z
  float plane_specular = 0;
  int plane_shininess = 1;
  const Backdrop* backdrop = nullptr;
  struct BackdropFrame {  // the background's animation state in this frame
    float scroll_x = 0, scroll_y = 0;
    int slide = 0, next_slide = 0;
    float fade = 0;
    struct Blob {
      float x, y, radius;  // mm on the plane
      float rgb[3];
    };
    std::array<Blob, 5> blobs{};
    int blob_count = 0;
  } backdrop_frame;
  int frame = 0;
  std::uint64_t texture_seed = 0;  // the user's skin pattern
  // The hand begins at the wrist joint: forearm-capsule surface on the hand's side of the
  // plane through the wrist, normal to the forearm, is hand (the capsule's rounded end
  // stands out of the palm there). A zero direction labels by material alone.
  Eigen::Vector3f wrist = Eigen::Vector3f::Zero(), forearm_direction = Eigen::Vector3f::Zero();

  int add_material(const Material& m);
  void add_capsule(const Capsule& c, int material, const SurfaceFrame& surface = {});
  void add_ellipsoid(const Eigen::Vector3f& centre, const Eigen::Matrix3f& rotation, const Eigen::Vector3f& half_axes,
                     int material, const SurfaceFrame& surface = {});
};

// The background plane's albedo over time: textures made once per scene, animated by frame.
class Backdrop {
 public:
  Backdrop(Background kind, const StereoRig& rig, float plane_z, std::uint64_t seed, bool is_static);
  void animate(int frame, FrameScene::BackdropFrame& out) const;
  Eigen::Vector3f albedo(float x_mm, float y_mm, const FrameScene::BackdropFrame& f) const;
  void account(BufferList& buffers) const {
    std::size_t bytes = heap_bytes(base_.rgb) + slides_.capacity() * sizeof(Texture);
    for (const Texture& slide : slides_) bytes += heap_bytes(slide.rgb);
    buffers.add("backdrop textures", bytes);
  }

 private:
  Background kind_;
  bool static_;
  std::uint64_t seed_;
  Texture base_;
  std::vector<Texture> slides_;     // B4
  float screen_[4] = {0, 0, 0, 0};  // B4: x0, y0, x1, y1 of the projection screen
};

// One recorded session: a background, its user (face, shoulders, skin tone, sleeve) and
// lighting, plus the moving distractors; static = the training sequence's background.
struct SceneOptions {
  Background background = Background::b1;
  std::uint64_t seed = 1;
  Handedness side = Handedness::left;
  bool sleeve = true;
  bool is_static = false;
  float skin_texture = 0;  // Material::texture of the hand's and forearm's skin
};

// compose() adds the hand first: its capsules keep their HandGeometry indices and the palm
// ellipsoid follows them.
constexpr int kPalmShape = HandGeometry::kCapsules;

class SceneModel {
 public:
  SceneModel(const SceneOptions& options, const StereoRig& rig);
  void account(BufferList& buffers) const { backdrop_.account(buffers); }
  // Fills `out` for one frame with the hand posed in it (no allocation).
  void compose(const HandGeometry& hand, int frame, float skin_shift, FrameScene& out) const;

 private:
  SceneOptions options_;
  float plane_z_;
  Backdrop backdrop_;
  Light light_;
  Eigen::Vector3f skin_, jacket_, hair_;
  std::uint64_t texture_seed_;
  Eigen::Vector3f head_;  // the user's head centre
  struct Walker {
    float x0, z, speed, phase;
    Eigen::Vector3f skin, shirt;
  };
  std::array<Walker, 2> walkers_{};
  int walker_count_ = 0;
};

}  // namespace sh::synth

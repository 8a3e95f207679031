#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "image/image.hpp"
#include "input/rig.hpp"
#include "synth/scene.hpp"

namespace sh::synth {

// How one camera turns radiance into 8-bit values: per-channel gain, an offset, a gamma,
// and noise (read noise plus shot noise, in 8-bit units).
struct CameraResponse {
  Eigen::Vector3f gain{1, 1, 1};
  float offset = 0;
  float gamma = 2.2f;
  float read_noise = 1.5f;
  float shot_noise = 0.04f;          // variance per unit of value
  float encode(float linear) const;  // noise-free 8-bit value (not rounded)
};

struct RenderOptions {
  bool noise = true;      // sensor noise in the colour images and the active depth
  bool blur = true;       // slight optical blur (3x3 binomial)
  float misalign_px = 0;  // the right camera's rows sit this much lower (sub-pixel)
};

// One frame as both cameras and the depth sensor see it, with the ground truth.
struct RenderedFrame {
  ImageU8 left, right;  // RGB
  ImageU16 depth_mm;    // "active" depth from the left camera, 0 = no reading
  ImageF32 disparity;   // exact left-view disparity (px) of every pixel
  ImageU8 parts;        // Part per left pixel
  ImageU8 mask;         // 255 where the left pixel shows the hand
};

// Ray casts the scene for each camera in buffers sized at construction.
class Renderer {
 public:
  Renderer(const StereoRig& rig, const RenderOptions& options);
  void render(const FrameScene& scene, const CameraResponse& left, const CameraResponse& right,
              std::uint64_t noise_seed, RenderedFrame& out);
  // Depth (mm) of the last rendered view of each camera, before noise.
  const ImageF32& clean_depth(int camera) const { return views_[camera].z; }
  void account(BufferList& buffers) const;
  // Shape per pixel: 0 = background plane, else FrameScene shape index + 1.
  const std::vector<std::uint8_t>& clean_shapes(int camera) const { return views_[camera].shape; }

 private:
  struct View {
    ImageF32 z, normal, radiance, scratch;
    ImageU8 part;
    std::vector<std::uint8_t> shape;  // 0 = background plane, else shape index + 1
  };
  void cast(const FrameScene& scene, int camera);
  void shade(const FrameScene& scene, int camera);
  void blur(View& v);
  void expose(const View& v, const CameraResponse& response, std::uint64_t seed, ImageU8& out) const;
  void active_depth(std::uint64_t seed, ImageU16& out) const;

  StereoRig rig_;
  RenderOptions options_;
  std::array<View, 2> views_;
};

// The depth sensor's noise: standard deviation (mm) at a depth (mm).
float active_depth_sigma(float depth_mm);

}  // namespace sh::synth

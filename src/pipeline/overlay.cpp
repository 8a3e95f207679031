#include "pipeline/overlay.hpp"

#include <cstdio>

#include "image/draw.hpp"
#include "image/png_io.hpp"

namespace sh {
namespace {

struct Pixel {
  float u = 0;
  float v = 0;
};

Pixel project(const StereoRig& rig, float x, float y, float z) {
  return {rig.fx * x / z + rig.cx, rig.fy * y / z + rig.cy};
}

void draw_spheres(ImageU8& out, const track::TrackResult& r, const StereoRig& rig) {
  const track::SphereSet spheres = track::pose_model(r.pose, r.shape);
  for (int s = 0; s < track::kSpheres; ++s) {
    if (spheres.z[s] <= 1) continue;
    const Pixel p = project(rig, spheres.x[s], spheres.y[s], spheres.z[s]);
    draw_circle(out, p.u, p.v, rig.fx * spheres.r[s] / spheres.z[s], {60, 220, 60});
  }
}

void draw_skeleton(ImageU8& out, const HandJoints& j, const Rgb& colour, const StereoRig& rig) {
  for (int f = 0; f < 5; ++f)
    for (int k = 0; k < 4; ++k) {
      const auto& a = j[k == 0 ? 0 : 1 + 4 * f + k - 1];
      const auto& b = j[1 + 4 * f + k];
      if (a[2] <= 1 || b[2] <= 1) continue;
      const Pixel pa = project(rig, a[0], a[1], a[2]);
      const Pixel pb = project(rig, b[0], b[1], b[2]);
      draw_line(out, pa.u, pa.v, pb.u, pb.v, colour);
    }
}

}  // namespace

ImageU8 draw_overlay(const ImageU8& left, const track::TrackResult& result, const StereoRig& rig,
                     const HandJoints* truth) {
  ImageU8 out = left;
  draw_spheres(out, result, rig);
  if (truth) draw_skeleton(out, *truth, {230, 40, 40}, rig);
  draw_skeleton(out, result.smoothed, {250, 230, 40}, rig);
  return out;
}

OverlayPng::OverlayPng(std::string path, int frame, const StereoRig& rig)
    : path_(std::move(path)), frame_(frame), rig_(rig) {}

void OverlayPng::frame(const FrameOutcome& o) {
  if (o.number != frame_) return;
  write_png(path_, draw_overlay(o.frame.left, o.result, rig_, o.frame.has_joints ? &o.frame.joints : nullptr));
  written_ = true;
}

// A run stopped early, or one without an end, may never reach the frame.
void OverlayPng::finish() {
  if (written_) std::printf("overlay of frame %d: %s\n", frame_, path_.c_str());
}

}  // namespace sh

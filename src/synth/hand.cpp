#include "synth/hand.hpp"

#include <algorithm>
#include <numbers>

namespace sh::synth {
namespace {

using Eigen::AngleAxisf;
using Eigen::Matrix3f;
using Eigen::Vector3f;

// Left-hand frame: x towards the little finger, y along the fingers, z out of the palm;
// the palm centre is the origin. Bone lengths are the STB subject's (its labels hold them
// constant over all frames); positions and radii are ours.
struct FingerSpec {
  Vector3f base;       // MCP (thumb: its first labelled joint)
  Vector3f direction;  // rest direction of the first bone
  Vector3f curl;       // the side the finger flexes towards
  float length[3];
  float radius[4];  // at base, middle, distal joint and tip
};

const std::array<FingerSpec, kFingers>& finger_specs() {
  static const std::array<FingerSpec, kFingers> specs = [] {
    const Vector3f palm_side(0, 0, 1);
    const Vector3f thumb = Vector3f(-0.8f, 0.55f, 0.3f).normalized();
    const Vector3f across = Vector3f(0.6f, 0.1f, 0.8f);
    const Vector3f thumb_curl = (across - across.dot(thumb) * thumb).normalized();
    return std::array<FingerSpec, kFingers>{{
        {{28, 24, 0}, Vector3f(0.2f, 1, 0).normalized(), palm_side, {32, 15, 19}, {8.0f, 7.2f, 6.4f, 5.8f}},
        {{12, 36.8f, 0}, Vector3f(0.08f, 1, 0).normalized(), palm_side, {37, 23, 20}, {9.0f, 8.2f, 7.2f, 6.5f}},
        {{-5, 38.8f, 0}, Vector3f(0, 1, 0), palm_side, {40, 25, 21}, {9.5f, 8.6f, 7.6f, 6.8f}},
        {{-24, 34, 0}, Vector3f(-0.08f, 1, 0).normalized(), palm_side, {34, 22, 20}, {9.2f, 8.3f, 7.4f, 6.7f}},
        {{-23, -21, 5}, thumb, thumb_curl, {30, 28, 26}, {12.5f, 10.5f, 9.2f, 8.2f}},
    }};
  }();
  return specs;
}

const Vector3f kWrist(-3, -38, 0);
const Vector3f kForearm = Vector3f(0, -0.75f, -0.66f).normalized();
constexpr float kForearmLength = 300, kWristRadius = 23, kElbowRadius = 32;
const Vector3f kPalmCentre(2, 6, 0), kPalmAxes(36, 36, 12.5f);

constexpr float deg(float d) {
  return d * std::numbers::pi_v<float> / 180.0f;
}

}  // namespace

// Capsule order in pose_hand: per finger its three bones, then its metacarpal.
std::array<int, 2> joint_capsules(int joint) {
  if (joint == 0) return {-1, -1};
  const int f = (joint - 1) / 4, k = (joint - 1) % 4;
  switch (k) {
    case 0: return {4 * f, 4 * f + 3};
    case 1: return {4 * f, 4 * f + 1};
    case 2: return {4 * f + 1, 4 * f + 2};
    default: return {4 * f + 2, -1};
  }
}

const DofLimits& finger_limits() {
  static const DofLimits limits = [] {
    DofLimits l;
    l.lo.fill(-1e9f);
    l.hi.fill(1e9f);
    for (int f = 0; f < 4; ++f) {
      l.lo[finger_dof(f, 0)] = deg(-20);
      l.hi[finger_dof(f, 0)] = deg(90);
      l.lo[finger_dof(f, 1)] = deg(-20);
      l.hi[finger_dof(f, 1)] = deg(20);
      l.lo[finger_dof(f, 2)] = deg(0);
      l.hi[finger_dof(f, 2)] = deg(110);
      l.lo[finger_dof(f, 3)] = deg(0);
      l.hi[finger_dof(f, 3)] = deg(80);
    }
    l.lo[finger_dof(4, 0)] = deg(-20);
    l.hi[finger_dof(4, 0)] = deg(60);
    l.lo[finger_dof(4, 1)] = deg(-20);
    l.hi[finger_dof(4, 1)] = deg(50);
    l.lo[finger_dof(4, 2)] = deg(0);
    l.hi[finger_dof(4, 2)] = deg(60);
    l.lo[finger_dof(4, 3)] = deg(-15);
    l.hi[finger_dof(4, 3)] = deg(80);
    return l;
  }();
  return limits;
}

HandPose clamp_to_limits(HandPose pose) {
  const DofLimits& l = finger_limits();
  for (int i = 0; i < kDofs; ++i) pose[i] = std::clamp(pose[i], l.lo[i], l.hi[i]);
  return pose;
}

HandGeometry pose_hand(const HandPose& pose, const HandShape& shape) {
  const Matrix3f r0 = Vector3f(1, -1, -1).asDiagonal();
  const Matrix3f rotation = (AngleAxisf(pose[rz], Vector3f::UnitZ()) * AngleAxisf(pose[ry], Vector3f::UnitY()) *
                             AngleAxisf(pose[rx], Vector3f::UnitX()))
                                .toRotationMatrix() *
                            r0;
  const Vector3f mirror(shape.side == Handedness::left ? 1.0f : -1.0f, 1, 1);
  const Vector3f origin(pose[tx], pose[ty], pose[tz]);
  const float s = shape.scale;
  auto to_camera = [&](const Vector3f& p) -> Vector3f { return rotation * (s * p.cwiseProduct(mirror)) + origin; };
  auto dir_to_camera = [&](const Vector3f& d) -> Vector3f { return rotation * d.cwiseProduct(mirror); };

  // to_camera's linear part is s times an orthogonal matrix (a reflection for the right
  // hand): its inverse is the transpose over s.
  const Matrix3f to_hand = (rotation * Matrix3f(mirror.asDiagonal())).transpose() / s;
  const SurfaceFrame hand_surface{to_hand, origin};

  HandGeometry g;
  int c = 0;
  auto add = [&](const Vector3f& a, const Vector3f& b, float ra, float rb, HandPart part, const SurfaceFrame& surface) {
    g.capsules[c] = {to_camera(a), to_camera(b), s * ra, s * rb};
    g.surfaces[c] = surface;
    g.parts[c++] = part;
  };
  g.joints[0] = {origin.x(), origin.y(), origin.z()};
  g.joint_radius[0] = s * kPalmAxes.z();
  for (int f = 0; f < kFingers; ++f) {
    const FingerSpec& spec = finger_specs()[f];
    const Vector3f axis = spec.direction.cross(spec.curl);
    Matrix3f frame = AngleAxisf(pose[finger_dof(f, 1)], spec.curl).toRotationMatrix();
    Vector3f joint = spec.base;
    std::array<Vector3f, 4> chain{joint};
    // A bone's point has the hand-frame coordinates it has in the rest pose, so that no
    // two bones share a pattern and straight fingers show no seam at their joints.
    Vector3f rest = spec.base;
    std::array<SurfaceFrame, 3> bones;
    for (int bone = 0; bone < 3; ++bone) {
      frame = frame * AngleAxisf(pose[finger_dof(f, bone == 0 ? 0 : bone + 1)], axis).toRotationMatrix();
      bones[bone] = {frame.transpose() * to_hand, to_camera(joint) - s * dir_to_camera(frame * rest)};
      joint += spec.length[bone] * (frame * spec.direction);
      rest += spec.length[bone] * spec.direction;
      chain[bone + 1] = joint;
    }
    for (int k = 0; k < 4; ++k) {
      const Vector3f p = to_camera(chain[k]);
      g.joints[1 + 4 * f + k] = {p.x(), p.y(), p.z()};
      // At the base the knuckles and the metacarpal widen the hand a little.
      g.joint_radius[1 + 4 * f + k] = s * (spec.radius[k] + (k == 0 ? 1.0f : 0.0f));
    }
    // The tip label sits just inside the finger's end, as on a labelled fingertip.
    const Vector3f tip_centre = chain[3] - 0.8f * spec.radius[3] * (frame * spec.direction);
    add(chain[0], chain[1], spec.radius[0], spec.radius[1], HandPart::finger, bones[0]);
    add(chain[1], chain[2], spec.radius[1], spec.radius[2], HandPart::finger, bones[1]);
    add(chain[2], tip_centre, spec.radius[2], spec.radius[3], HandPart::finger, bones[2]);
    if (f < 4)
      add(Vector3f(0.45f * spec.base.x(), -26, 0), spec.base, 11.0f, spec.radius[0] + 0.5f, HandPart::palm,
          hand_surface);
    else
      add(Vector3f(-8, -28, 2), spec.base, 15.0f, spec.radius[0], HandPart::palm, hand_surface);
  }
  add(finger_specs()[3].base, finger_specs()[0].base, 10.0f, 8.5f, HandPart::palm, hand_surface);  // knuckles
  add(kWrist, kWrist + kForearmLength * kForearm, kWristRadius, kElbowRadius, HandPart::forearm, hand_surface);
  g.palm_centre = to_camera(kPalmCentre);
  g.palm_axes = s * kPalmAxes;
  g.palm_rotation = rotation * Eigen::Matrix3f(mirror.asDiagonal());
  g.palm_surface = hand_surface;
  g.wrist = to_camera(kWrist);
  g.forearm_direction = dir_to_camera(kForearm);
  return g;
}

}  // namespace sh::synth

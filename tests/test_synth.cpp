// The synthetic stereo hand generator: geometry, kinematics, determinism and the ground
// truth's consistency with what is rendered.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "expect_error.hpp"
#include "synth/rng.hpp"
#include "synth/synth_source.hpp"

namespace {

using namespace sh::synth;
using Eigen::Vector3f;

// The convex hull of two spheres is the union of the spheres between them; its signed
// distance, sampled along the axis.
float hull_distance(const Capsule& c, const Vector3f& p) {
  float best = INFINITY;
  for (int i = 0; i <= 2000; ++i) {
    const float t = i / 2000.0f;
    best = std::min(best, (p - (c.a + t * (c.b - c.a))).norm() - (c.ra + t * (c.rb - c.ra)));
  }
  return best;
}

TEST(SynthGeometry, CapsuleHitsAreTheHullsFirstSurfacePoint) {
  Random rng(7);
  int hits = 0;
  for (int n = 0; n < 300; ++n) {
    const Capsule c{Vector3f(rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(480, 520)),
                    Vector3f(rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(460, 540)), rng.uniform(4, 15),
                    rng.uniform(4, 15)};
    const Vector3f o(rng.uniform(-30, 30), rng.uniform(-30, 30), 0);
    const Vector3f target = 0.5f * (c.a + c.b) + Vector3f(rng.uniform(-25, 25), rng.uniform(-25, 25), 0);
    const Vector3f v = (target - o) / target.z();
    Vector3f normal;
    const float s = hit_capsule(o, v, c, &normal);
    const float end = s == kMiss ? 700.0f : s;
    for (int k = 0; k < 200; ++k)  // nothing of the hull before the hit
      ASSERT_GT(hull_distance(c, o + (end * k / 200.0f) * v), -0.02f) << "ray " << n << " passes through the hull";
    if (s == kMiss) continue;
    ++hits;
    const Vector3f p = o + s * v;
    EXPECT_NEAR(hull_distance(c, p), 0.0f, 0.02f) << "ray " << n;
    // The normal points out of the hull.
    EXPECT_NEAR(normal.norm(), 1.0f, 1e-4f);
    EXPECT_GT(hull_distance(c, p + 0.5f * normal), 0.45f);
  }
  EXPECT_GT(hits, 50);
}

TEST(SynthGeometry, EllipsoidHitLiesOnTheSurface) {
  const Eigen::Matrix3f r = Eigen::AngleAxisf(0.4f, Vector3f(1, 2, 3).normalized()).toRotationMatrix();
  const Vector3f axes(30, 20, 10), centre(5, -3, 400);
  const Ellipsoid e{centre, axes.cwiseInverse().asDiagonal() * r.transpose()};
  Vector3f normal;
  const float s = hit_ellipsoid(Vector3f::Zero(), Vector3f(0.01f, -0.005f, 1), e, &normal);
  ASSERT_NE(s, kMiss);
  const Vector3f local = axes.cwiseInverse().asDiagonal() * r.transpose() * (Vector3f(0.01f, -0.005f, 1) * s - centre);
  EXPECT_NEAR(local.norm(), 1.0f, 1e-4f);
  EXPECT_LT(normal.z(), 0);  // facing the camera
  EXPECT_EQ(hit_ellipsoid(Vector3f::Zero(), Vector3f(1, 0, 1), e, nullptr), kMiss);
}

float distance(const sh::HandJoints& j, int a, int b) {
  return std::hypot(j[a][0] - j[b][0], j[a][1] - j[b][1], j[a][2] - j[b][2]);
}

TEST(SynthHand, BoneLengthsAreTheStbSubjectsScaledAndFixedOverPoses) {
  // STB's labels keep these lengths (mm) over all 1500 frames of B1Counting.
  const float bones[5][3] = {{32, 15, 19}, {37, 23, 20}, {40, 25, 21}, {34, 22, 20}, {30, 28, 26}};
  const PoseSequence poses(Motion::random, 3, Handedness::left);
  for (const float scale : {0.9f, 1.1f})
    for (int frame = 0; frame < 200; frame += 13) {
      const HandGeometry g = pose_hand(poses.at(frame), {scale, Handedness::left});
      for (int f = 0; f < 5; ++f)
        for (int b = 0; b < 3; ++b)
          EXPECT_NEAR(distance(g.joints, 1 + 4 * f + b, 2 + 4 * f + b), scale * bones[f][b], 1e-3f * 40);
      EXPECT_NEAR(distance(g.joints, 0, 9), scale * 39.1f, 0.5f);  // palm to middle MCP
    }
}

TEST(SynthHand, PosesStayWithinTheJointLimitsAndMoveSmoothly) {
  const DofLimits& l = finger_limits();
  for (const Motion m : {Motion::counting, Motion::random, Motion::training}) {
    const PoseSequence poses(m, 11, Handedness::left);
    HandPose previous = poses.at(0);
    for (int frame = 0; frame < 600; ++frame) {
      const HandPose p = poses.at(frame);
      for (int i = first_finger_dof; i < kDofs; ++i) {
        EXPECT_GE(p[i], l.lo[i] - 1e-6f);
        EXPECT_LE(p[i], l.hi[i] + 1e-6f);
        EXPECT_LT(std::abs(p[i] - previous[i]), 0.25f) << to_string(m) << " frame " << frame << " dof " << i;
      }
      for (int i = rx; i <= rz; ++i) EXPECT_LT(std::abs(p[i] - previous[i]), 0.2f) << to_string(m) << " " << frame;
      EXPECT_LT(std::hypot(p[tx] - previous[tx], p[ty] - previous[ty], p[tz] - previous[tz]), 40.0f);
      EXPECT_GE(p[tz], 300.0f);
      EXPECT_LE(p[tz], 900.0f);
      previous = p;
    }
  }
}

// Stereo can only measure what both cameras see: the benchmark's hands stay in front of
// the rig (a joint may leave the right view now and then, a hand may not).
TEST(SynthHand, BothCamerasSeeTheHand) {
  const sh::StereoRig rig;
  for (const Handedness side : {Handedness::left, Handedness::right})
    for (const Motion m : {Motion::counting, Motion::random})
      for (const std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
        const PoseSequence poses(m, seed, side);
        int frames_out = 0, joints_out = 0;
        const int frames = 600;
        for (int frame = 0; frame < frames; ++frame) {
          const HandGeometry g = pose_hand(poses.at(frame), {1.0f, side});
          int out = 0;
          for (const auto& j : g.joints)
            for (const float camera_x : {0.0f, rig.baseline_mm}) {
              const float x = rig.cx + rig.fx * (j[0] - camera_x) / j[2];
              out += x < 0 || x >= rig.width;
            }
          joints_out += out;
          frames_out += out > 3;
        }
        const char* hand = side == Handedness::left ? "left" : "right";
        EXPECT_LE(frames_out, frames / 50) << hand << " " << to_string(m) << " seed " << seed;
        EXPECT_LE(joints_out, frames * 21 / 100) << hand << " " << to_string(m) << " seed " << seed;
      }
}

// The skin's texture is a function of these coordinates: they must stay on the bone
// whatever the hand does, and be mm of the unscaled hand.
TEST(SynthHand, SurfaceCoordinatesMoveWithTheBones) {
  const PoseSequence poses(Motion::random, 5, Handedness::left);
  for (const Handedness side : {Handedness::left, Handedness::right}) {
    HandPose a = poses.at(10), moved = a, bent = poses.at(90);
    moved[rx] += 0.4f;
    moved[ry] -= 0.7f;
    moved[rz] += 1.1f;
    moved[tx] += 30;
    moved[tz] += 120;
    const HandGeometry ga = pose_hand(a, {1.1f, side}), gm = pose_hand(moved, {1.1f, side}),
                       gb = pose_hand(bent, {0.9f, side});
    // The rigid motion from a to moved, known from the palm's frame.
    const Eigen::Matrix3f turn = gm.palm_rotation * ga.palm_rotation.transpose();
    auto move = [&](const Vector3f& p) -> Vector3f { return turn * (p - ga.palm_centre) + gm.palm_centre; };
    Random rng(7);
    for (int k = 0; k < HandGeometry::kCapsules; ++k) {
      const Capsule& ca = ga.capsules[k];
      const Capsule& cb = gb.capsules[k];
      const SurfaceFrame &sa = ga.surfaces[k], &sm = gm.surfaces[k], &sb = gb.surfaces[k];
      for (int i = 0; i < 4; ++i) {
        const Vector3f p = ca.a + Vector3f(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-10, 10));
        EXPECT_LT((sm.local(move(p)) - sa.local(p)).norm(), 1e-3f) << "capsule " << k;
      }
      // Articulated and scaled otherwise: the bone's ends keep their coordinates.
      EXPECT_LT((sb.local(cb.a) - sa.local(ca.a)).norm(), 2e-3f) << "capsule " << k;
      EXPECT_LT((sb.local(cb.b) - sa.local(ca.b)).norm(), 2e-3f) << "capsule " << k;
      EXPECT_NEAR((sa.local(ca.b) - sa.local(ca.a)).norm(), (ca.b - ca.a).norm() / 1.1f, 1e-3f);
    }
    const Vector3f p = ga.palm_centre + Vector3f(5, -8, 3);
    EXPECT_LT((gm.palm_surface.local(move(p)) - ga.palm_surface.local(p)).norm(), 1e-3f);
    // Roll: the middle bone swings about a hinge fixed to the proximal bone, so in the
    // proximal bone's coordinates its far end stays in one plane, however the hand and
    // the proximal bone itself turn.
    for (int f = 0; f < 5; ++f) {
      std::array<Vector3f, 3> swing;
      for (int i = 0; i < 3; ++i) {
        HandPose q = poses.at(10 + 40 * i);
        q[finger_dof(f, 2)] = 0.3f + 0.4f * static_cast<float>(i);
        q[finger_dof(f, 3)] = 0.2f;
        const HandGeometry g = pose_hand(q, {1.0f, side});
        auto joint = [&](int j) { return Vector3f(g.joints[j][0], g.joints[j][1], g.joints[j][2]); };
        const SurfaceFrame& proximal = g.surfaces[4 * f];
        swing[i] = (proximal.local(joint(3 + 4 * f)) - proximal.local(joint(2 + 4 * f))).normalized();
      }
      EXPECT_LT(std::abs(swing[0].dot(swing[1].cross(swing[2]))), 1e-3f) << "finger " << f;
    }
  }
}

TEST(SynthHand, RightHandIsTheMirrorImage) {
  HandPose p{};
  p[tz] = 500;
  p[finger_dof(3, 0)] = 0.5f;
  p[finger_dof(4, 1)] = 0.3f;
  const HandGeometry left = pose_hand(p, {1.0f, Handedness::left});
  const HandGeometry right = pose_hand(p, {1.0f, Handedness::right});
  for (int j = 0; j < 21; ++j) {
    EXPECT_NEAR(right.joints[j][0], -left.joints[j][0], 1e-3f);
    EXPECT_NEAR(right.joints[j][1], left.joints[j][1], 1e-3f);
    EXPECT_NEAR(right.joints[j][2], left.joints[j][2], 1e-3f);
  }
  // Left hand, palm to the camera: the thumb is on the image's left (as in STB).
  EXPECT_LT(left.joints[20][0], left.joints[4][0]);
}

TEST(SynthOptions, BadOptionsNameTheProblem) {
  SynthOptions o;
  o.rig.width = 0;
  expect_error([&] { o.validate(); }, "camera size 0x480");
  o = {};
  o.rig.baseline_mm = -60;
  expect_error([&] { o.validate(); }, "baseline must be positive");
  o = {};
  o.frames = 0;
  expect_error([&] { o.validate(); }, "--frames");
  o = {};
  o.skin_texture = -0.1f;
  expect_error([&] { o.validate(); }, "--skin-texture must lie in 0 .. 0.5");
  o = {};
  o.rig.fx = 0;
  expect_error([&] { SynthSequence s(o); }, "focal lengths");
  expect_error([] { parse_background("B7"); }, "unknown background 'B7'");
  expect_error([] { parse_motion("dance"); }, "unknown pose set 'dance'");
  EXPECT_EQ(parse_background("b3"), Background::b3);
}

// Small frames keep the test quick under qemu; the scene scales with the rig.
SynthOptions small(Background b, Motion m) {
  SynthOptions o;
  o.background = b;
  o.motion = m;
  o.frames = 60;
  o.rig.width = 320;
  o.rig.height = 240;
  o.rig.fx = o.rig.fy = 411.4f;
  o.rig.cx = 159.2f;
  o.rig.cy = 125.2f;
  return o;
}

TEST(SynthSource, SameSeedSameBytesOtherSeedOtherBytes) {
  SynthOptions o = small(Background::b5, Motion::random);
  o.frames = 3;
  SynthSource a(o), b(o);
  o.seed = 2;
  SynthSource c(o);
  for (int f = 0; f < 3; ++f) {
    const sh::StereoFrame* fa = a.next();
    const sh::StereoFrame* fb = b.next();
    const sh::StereoFrame* fc = c.next();
    ASSERT_TRUE(fa && fb && fc);
    EXPECT_EQ(fa->left.pixels, fb->left.pixels);
    EXPECT_EQ(fa->right.pixels, fb->right.pixels);
    EXPECT_EQ(fa->depth_mm.pixels, fb->depth_mm.pixels);
    EXPECT_EQ(fa->mask.pixels, fb->mask.pixels);
    EXPECT_NE(fa->left.pixels, fc->left.pixels);
  }
  EXPECT_EQ(a.next(), nullptr);
}

// Right value -> the left camera's value for the same radiance (the responses are known).
float right_to_left(float v, int c, const CameraResponse& l, const CameraResponse& r) {
  const float x = std::pow(std::clamp(v / 255.0f, 0.0f, 1.0f), r.gamma);
  return l.encode(l.gain[c] * (x - r.offset) / r.gain[c] + l.offset);
}

struct Consistency {
  int joints = 0, on_mask = 0, visible = 0, side_on = 0, within_radius = 0, sensor_ok = 0;
  double residual = 0, shifted_residual = 0;  // median |left - warped right| on the hand
  double noise = 0;                           // expected sd of that difference
};

Consistency check_frame(const SynthSequence& seq, int frame) {
  const SynthOptions& o = seq.options();
  Renderer renderer(o.rig, o.render);
  RenderedFrame f = make_rendered_frame(o.rig);
  const SynthTruth t = seq.render(frame, renderer, f);
  const int w = o.rig.width, h = o.rig.height;
  Consistency c;
  const auto& shapes = renderer.clean_shapes(0);
  for (int j = 0; j < 21; ++j) {
    const auto& p = t.joints[j];
    const int u = static_cast<int>(std::lround(o.rig.fx * p[0] / p[2] + o.rig.cx));
    const int v = static_cast<int>(std::lround(o.rig.fy * p[1] / p[2] + o.rig.cy));
    if (u < 1 || v < 1 || u >= w - 1 || v >= h - 1) continue;
    ++c.joints;
    bool near_mask = false;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) near_mask |= f.mask.at(u + dx, v + dy) == 255;
    c.on_mask += near_mask;
    // Visible: the surface at the joint's pixel belongs to the joint's own bones.
    const int shape = shapes[static_cast<std::size_t>(v) * w + u] - 1;
    const auto own = joint_capsules(j);
    if (!(j == 0 ? shape == kPalmShape : shape == own[0] || shape == own[1])) continue;
    ++c.visible;
    const float clean = renderer.clean_depth(0).at(u, v);
    const float sensor = f.depth_mm.at(u, v);
    const float r = t.geometry.joint_radius[j];
    c.sensor_ok += sensor == 0 || std::abs(clean - sensor) <= 4 * active_depth_sigma(clean) + 1;
    // Where the joint's bones are seen side-on (at angle phi > 60 degrees to the ray), the
    // surface is in front of the joint by at most its radius / sin(phi).
    if (j == 0) continue;
    const Vector3f ray = Vector3f(p[0], p[1], p[2]).normalized();
    float sin_phi = 1;
    for (const int k : own)
      if (k >= 0) {
        const Capsule& bone = t.geometry.capsules[k];
        sin_phi = std::min(sin_phi, ray.cross((bone.b - bone.a).normalized()).norm());
      }
    if (sin_phi < 0.87f) continue;
    ++c.side_on;
    const float gap = p[2] - clean;
    c.within_radius += gap >= -0.01f && gap <= 1.1f * r / sin_phi;
  }
  // Warp the right image by the exact disparity onto the hand's interior pixels that the
  // right camera sees too.
  const CameraResponse& L = seq.response(0);
  const CameraResponse& R = seq.response(1);
  std::vector<float> residual, shifted;
  double expected = 0;
  for (int y = 3; y < h - 3; ++y)
    for (int x = 3; x < w - 3; ++x) {
      bool interior = true;
      for (int d = -3; d <= 3 && interior; ++d) interior = f.mask.at(x + d, y) && f.mask.at(x, y + d);
      if (!interior) continue;
      const float d = f.disparity.at(x, y);
      const float xr = x - d;
      const int x0 = static_cast<int>(std::floor(xr));
      if (x0 < 0 || x0 + 2 >= w) continue;
      if (std::abs(renderer.clean_depth(1).at(x0, y) - renderer.clean_depth(0).at(x, y)) > 5) continue;  // occluded
      for (const float shift : {0.0f, 1.0f}) {
        const float xs = xr + shift;
        const int i0 = static_cast<int>(std::floor(xs));
        const float a = xs - i0;
        double sum = 0;
        for (int ch = 0; ch < 3; ++ch) {
          const float vr = (1 - a) * f.right.at(i0, y, ch) + a * f.right.at(i0 + 1, y, ch);
          sum += std::abs(f.left.at(x, y, ch) - right_to_left(vr, ch, L, R));
        }
        (shift == 0 ? residual : shifted).push_back(static_cast<float>(sum / 3));
      }
      const float v = f.left.at(x, y, 1);
      expected += L.read_noise * L.read_noise + L.shot_noise * v;
    }
  auto median = [](std::vector<float>& v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  if (!residual.empty()) {
    c.noise = std::sqrt(2 * expected / residual.size());
    c.residual = median(residual);
    c.shifted_residual = median(shifted);
  }
  return c;
}

TEST(SynthTruth, JointsDepthAndDisparityAgreeWithTheRenderedImages) {
  for (int b = 1; b <= 6; ++b)
    for (const Motion m : {Motion::counting, Motion::random}) {
      const SynthSequence seq(small(static_cast<Background>(b), m));
      for (const int frame : {0, 41}) {
        const Consistency c = check_frame(seq, frame);
        const std::string where = seq.options().sequence_name() + " frame " + std::to_string(frame);
        ASSERT_GE(c.joints, 15) << where;
        // Every joint is inside the hand, so it projects onto the hand unless the forearm
        // comes in front (large rotations).
        EXPECT_GE(c.on_mask, c.joints - 2) << where;
        EXPECT_GE(c.visible, 8) << where;
        EXPECT_EQ(c.sensor_ok, c.visible) << where;
        EXPECT_EQ(c.within_radius, c.side_on) << where;
        // The median absolute difference of two Gaussians of sd s is about 0.95 s.
        EXPECT_LT(c.residual, 1.2 * c.noise + 0.5) << where << ", noise sd " << c.noise;
        EXPECT_GT(c.noise, 1.0) << where;
      }
    }
}

TEST(SynthTruth, WarpingByTheWrongDisparityShows) {
  // The check above can fail: on the textured B1 cloth a 1 px error is plainly visible.
  SynthOptions o = small(Background::b1, Motion::counting);
  o.render.noise = false;
  const Consistency c = check_frame(SynthSequence(o), 0);
  EXPECT_LT(c.residual, 1.5);
  EXPECT_GT(c.shifted_residual, c.residual + 0.3);
}

TEST(SynthTruth, HandMaskEndsAtTheWristPlane) {
  // The forearm capsule's rounded end stands out of the palm; on the hand's side of the
  // wrist it is hand, beyond it forearm (a sleeve hides all of that but the end).
  constexpr int kForearmShape = HandGeometry::kCapsules - 1;
  int hand_side = 0, arm_side = 0;
  for (const Background b : {Background::b2, Background::b6})
    for (const Motion m : {Motion::counting, Motion::random}) {
      SynthOptions options = small(b, m);
      options.sleeve = b == Background::b6;  // a bare forearm shows beyond the wrist
      const SynthSequence seq(options);
      const SynthOptions& o = seq.options();
      Renderer renderer(o.rig, o.render);
      RenderedFrame f = make_rendered_frame(o.rig);
      for (const int frame : {0, 20, 41}) {
        const SynthTruth t = seq.render(frame, renderer, f);
        const auto& shapes = renderer.clean_shapes(0);
        for (int y = 0; y < o.rig.height; ++y)
          for (int x = 0; x < o.rig.width; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * o.rig.width + x;
            if (shapes[i] - 1 != kForearmShape) continue;
            const float z = renderer.clean_depth(0).at(x, y);
            const Vector3f p(z * (x - o.rig.cx) / o.rig.fx, z * (y - o.rig.cy) / o.rig.fy, z);
            const float beyond = (p - t.geometry.wrist).dot(t.geometry.forearm_direction);
            if (std::abs(beyond) < 0.01f) continue;  // rounding decides on the plane itself
            const bool before_wrist = beyond < 0;
            (before_wrist ? hand_side : arm_side)++;
            ASSERT_EQ(f.mask.pixels[i], before_wrist ? 255 : 0)
                << seq.options().sequence_name() << " frame " << frame << " at " << x << "," << y;
          }
      }
    }
  EXPECT_GT(hand_side, 100);
  EXPECT_GT(arm_side, 100);
}

}  // namespace

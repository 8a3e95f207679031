// The tracker's hand model, cost and tracking on frames from the synthetic generator.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "expect_error.hpp"
#include "pipeline/hand_pipeline.hpp"
#include "synth/rng.hpp"
#include "synth/synth_source.hpp"
#include "track/cost.hpp"
#include "track/hand_model.hpp"
#include "track/observation.hpp"
#include "track/tracker.hpp"

namespace {

using namespace sh::track;
namespace synth = sh::synth;

Handedness to_track(synth::Handedness s) {
  return s == synth::Handedness::left ? Handedness::left : Handedness::right;
}

float distance(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

float mean_joint_error(const sh::HandJoints& a, const sh::HandJoints& b) {
  float sum = 0;
  for (int j = 0; j < kJoints; ++j) sum += distance(a[j], b[j]);
  return sum / kJoints;
}

// A random pose within the limits, the hand somewhere in front of the camera.
Pose random_pose(std::uint64_t seed) {
  synth::Random rng(seed);
  Pose p{};
  for (int i = first_finger_dof; i < kDofs; ++i) p[i] = rng.uniform(pose_lower()[i], pose_upper()[i]);
  p[tx] = rng.uniform(-100, 100);
  p[ty] = rng.uniform(-80, 80);
  p[tz] = rng.uniform(400, 800);
  for (int i = rx; i <= rz; ++i) p[i] = rng.uniform(-1.2f, 1.2f);
  return p;
}

TEST(TrackModel, JointsMatchTheGenerator) {
  for (auto side : {synth::Handedness::left, synth::Handedness::right})
    for (float scale : {0.9f, 1.0f, 1.1f})
      for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        const Pose p = random_pose(seed);
        synth::HandPose gp;
        std::copy(p.begin(), p.end(), gp.begin());
        const sh::HandJoints want = synth::pose_hand(gp, {scale, side}).joints;
        const sh::HandJoints got = pose_joints(p, {scale, to_track(side)});
        sh::HandJoints from_model;
        pose_model(p, {scale, to_track(side)}, &from_model);
        for (int j = 0; j < kJoints; ++j) {
          EXPECT_LT(distance(got[j], want[j]), 0.5f) << "joint " << j << " seed " << seed << " scale " << scale;
          EXPECT_EQ(from_model[j], got[j]);
        }
      }
}

TEST(TrackModel, SpheresLieOnTheGeneratorsHand) {
  // Every sphere centre sits inside one of the generator's capsules or its palm.
  const Pose p = random_pose(3);
  synth::HandPose gp;
  std::copy(p.begin(), p.end(), gp.begin());
  const synth::HandGeometry g = synth::pose_hand(gp, {1.0f, synth::Handedness::left});
  const SphereSet s = pose_model(p, {});
  for (int k = 0; k < kSpheres; ++k) {
    const Eigen::Vector3f c(s.x[k], s.y[k], s.z[k]);
    float inside = 1e9f;  // distance from the centre to the nearest capsule axis, less its radius
    for (const synth::Capsule& cap : g.capsules) {
      const Eigen::Vector3f ab = cap.b - cap.a;
      const float t = std::clamp((c - cap.a).dot(ab) / ab.squaredNorm(), 0.0f, 1.0f);
      inside = std::min(inside, (c - (cap.a + t * ab)).norm() - (cap.ra + t * (cap.rb - cap.ra)));
    }
    const Eigen::Vector3f local = g.palm_rotation.transpose() * (c - g.palm_centre);
    if (local.cwiseQuotient(g.palm_axes).norm() <= 1.0f) inside = std::min(inside, -1.0f);
    EXPECT_LT(inside, 0.5f) << "sphere " << k;
    EXPECT_GT(s.r[k], 5.0f);
    EXPECT_LT(s.r[k], k == kPalmSpheres - 1 ? 23.0f : 16.0f);  // the heel, as thick as the wrist
  }
}

// Finite differences of sphere centres (and joints) against the analytic Jacobians.
TEST(TrackModel, JacobiansMatchFiniteDifferences) {
  for (auto side : {Handedness::left, Handedness::right})
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      Pose p = clamp_to_limits(random_pose(100 + seed));
      // Keep away from the limits so both-sided differences stay inside them.
      for (int i = first_finger_dof; i < kDofs; ++i)
        p[i] = std::clamp(p[i], pose_lower()[i] + 0.01f, pose_upper()[i] - 0.01f);
      const HandShape shape{1.05f, side};
      SphereJacobians jac;
      pose_model(p, shape, nullptr, &jac);
      JointJacobians jj;
      pose_joints(p, shape, &jj);
      for (int dof = 0; dof < kDofs; ++dof) {
        const float step = dof < 3 ? 0.5f : 1e-2f;
        Pose a = p, b = p;
        a[dof] += step;
        b[dof] -= step;
        const SphereSet sa = pose_model(a, shape), sb = pose_model(b, shape);
        for (int k = 0; k < kSpheres; ++k) {
          const Eigen::Vector3f fd((sa.x[k] - sb.x[k]) / (2 * step), (sa.y[k] - sb.y[k]) / (2 * step),
                                   (sa.z[k] - sb.z[k]) / (2 * step));
          const PointDofs d = point_dofs(sa.finger[k], sa.bone[k]);
          Eigen::Vector3f analytic = Eigen::Vector3f::Zero();
          for (int c = 0; c < d.count; ++c)
            if (d.dof[c] == dof) analytic = jac[k].col(c);
          EXPECT_LT((fd - analytic).norm(), 0.02f + 0.002f * fd.norm()) << "sphere " << k << " dof " << dof;
        }
        const sh::HandJoints ja = pose_joints(a, shape), jb = pose_joints(b, shape);
        for (int j = 0; j < kJoints; ++j) {
          const PointDofs d = point_dofs(joint_finger(j), joint_bone(j));
          Eigen::Vector3f analytic = Eigen::Vector3f::Zero();
          for (int c = 0; c < d.count; ++c)
            if (d.dof[c] == dof) analytic = jj.d[j].col(c);
          for (int x = 0; x < 3; ++x)
            EXPECT_NEAR((ja[j][x] - jb[j][x]) / (2 * step), analytic[x], 0.02f + 0.002f * analytic.norm())
                << "joint " << j << " dof " << dof;
        }
      }
      // Scale.
      const sh::HandJoints ja = pose_joints(p, {1.06f, side}), jb = pose_joints(p, {1.04f, side});
      for (int j = 0; j < kJoints; ++j)
        for (int x = 0; x < 3; ++x) EXPECT_NEAR((ja[j][x] - jb[j][x]) / 0.02f, jj.d_scale[j][x], 0.05f);
    }
}

TEST(TrackModel, RotationAnglesRoundTrip) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Pose p = random_pose(seed);
    const auto a = rotation_angles(hand_rotation(p[rx], p[ry], p[rz]));
    EXPECT_NEAR(a[0], p[rx], 1e-4f);
    EXPECT_NEAR(a[1], p[ry], 1e-4f);
    EXPECT_NEAR(a[2], p[rz], 1e-4f);
  }
}

// A small rig (STB's Bumblebee2 at half resolution) keeps rendering quick, also under qemu.
sh::StereoRig small_rig() {
  sh::StereoRig r;
  r.width = 320;
  r.height = 240;
  r.fx = r.fy = 822.79041f / 2;
  r.cx = 318.47345f / 2;
  r.cy = 250.31296f / 2;
  return r;
}

CameraModel camera_of(const sh::StereoRig& r) {
  return {r.width, r.height, r.fx, r.fy, r.cx, r.cy};
}

synth::SynthOptions counting_options(int frames) {
  synth::SynthOptions o;
  o.background = synth::Background::b2;
  o.motion = synth::Motion::counting;
  o.frames = frames;
  o.rig = small_rig();
  o.hand_scale = 1.0f;
  return o;
}

void to_float(const sh::ImageU16& in, sh::ImageF32& out) {
  for (std::size_t i = 0; i < in.pixels.size(); ++i) out.pixels[i] = in.pixels[i];
}

// Frames of a synthetic sequence with GT depth and mask, and their observation.
struct Frames {
  synth::SynthSequence sequence;
  synth::Renderer renderer;
  synth::RenderedFrame frame;
  sh::ImageF32 depth;
  Observation obs;
  explicit Frames(const synth::SynthOptions& o)
      : sequence(o),
        renderer(o.rig, o.render),
        frame(synth::make_rendered_frame(o.rig)),
        depth(o.rig.width, o.rig.height),
        obs(camera_of(o.rig), 256) {}
  synth::SynthTruth render(int i) {
    const synth::SynthTruth t = sequence.render(i, renderer, frame);
    to_float(frame.depth_mm, depth);
    obs.set(frame.mask, depth);
    return t;
  }
};

Pose to_pose(const synth::HandPose& p) {
  Pose out;
  std::copy(p.begin(), p.end(), out.begin());
  return out;
}

TEST(TrackObservation, PointsAndPalmOnASyntheticFrame) {
  const auto o = counting_options(1);
  Frames f(o);
  const synth::SynthTruth t = f.render(0);
  const Observation& obs = f.obs;
  ASSERT_TRUE(obs.has_hand());
  EXPECT_EQ(obs.size(), 256);
  // Points lie on the model's surface near the GT pose (within sphere approximation).
  Cost cost(256);
  const CostTerms gt = cost.evaluate(obs, to_pose(t.pose), {t.hand_scale, Handedness::left});
  EXPECT_LT(std::sqrt(gt.data), 4.0f);
  const Eigen::Vector3f palm(t.joints[0][0], t.joints[0][1], t.joints[0][2]);
  EXPECT_LT((obs.palm_surface() - palm).head<2>().norm(), 30.0f);
  EXPECT_NEAR(obs.palm_surface().z(), palm.z(), 30.0f);
}

// The mask's fingers point from the palm the way the hand's fingers do in the image,
// over a Counting sequence (which folds and opens them); with none standing out there is
// no direction to give.
TEST(TrackObservation, FingerDirectionFollowsTheFingers) {
  const auto o = counting_options(40);
  Frames f(o);
  const sh::StereoRig& rig = o.rig;
  auto project = [&](const std::array<float, 3>& p) -> Eigen::Vector2f {
    return {rig.fx * p[0] / p[2] + rig.cx, rig.fy * p[1] / p[2] + rig.cy};
  };
  int given = 0, agree = 0;
  for (int i = 0; i < 40; i += 4) {
    const synth::SynthTruth t = f.render(i);
    if (!f.obs.has_finger_direction()) continue;
    ++given;
    // Palm centre towards the middle finger's base: the hand's up direction.
    const Eigen::Vector2f up = (project(t.joints[9]) - project(t.joints[0])).normalized();
    agree += up.dot(f.obs.finger_direction()) > 0.5f;
  }
  EXPECT_GE(given, 6);
  EXPECT_EQ(agree, given);
  sh::ImageU8 disc(rig.width, rig.height);
  for (int y = 0; y < rig.height; ++y)
    for (int x = 0; x < rig.width; ++x)
      disc.at(x, y) = (x - 160) * (x - 160) + (y - 120) * (y - 120) < 40 * 40 ? 255 : 0;
  sh::ImageF32 flat(rig.width, rig.height, 1, 500.0f);
  f.obs.set(disc, flat);
  EXPECT_FALSE(f.obs.has_finger_direction());
}

// ICPPSO and PSO compared at equal cost: as_pso() spends the ICP steps' evaluations on
// generations.
TEST(TrackConfig, PsoAtTheSameBudget) {
  const auto o = counting_options(1);
  Frames f(o);
  const synth::SynthTruth t = f.render(0);
  const TrackerConfig icppso = TrackerConfig::for_active_depth();
  const TrackerConfig pso = icppso.as_pso();
  EXPECT_EQ(pso.kind, TrackerKind::pso);
  long evaluations[2] = {0, 0}, searching[2] = {0, 0};
  int k = 0;
  for (const TrackerConfig& c : {icppso, pso}) {
    Tracker tracker(camera_of(o.rig), c), searcher(camera_of(o.rig), c);
    tracker.start_from(to_pose(t.pose), t.hand_scale);
    evaluations[k] = tracker.track(f.frame.mask, f.depth).cost_evaluations;
    searching[k++] = searcher.track(f.frame.mask, f.depth).cost_evaluations;
  }
  EXPECT_EQ(evaluations[0], evaluations[1]);
  EXPECT_GT(evaluations[0], 0);
  EXPECT_EQ(searching[0], searching[1]);  // the search's swarm too
  EXPECT_GT(searching[0], evaluations[0]);
}

TEST(TrackCost, LowestAtTheTruth) {
  const auto o = counting_options(40);
  Frames f(o);
  const Observation& obs = f.obs;
  Cost cost(256);
  synth::Random rng(7);
  for (int frame : {0, 20, 39}) {
    const synth::SynthTruth t = f.render(frame);
    const HandShape shape{t.hand_scale, Handedness::left};
    const Pose gt = to_pose(t.pose);
    const CostTerms at_gt = cost.evaluate(obs, gt, shape);
    std::printf("frame %d GT cost %.2f (data %.2f sil %.2f depth %.2f col %.2f)\n", frame, at_gt.total, at_gt.data,
                at_gt.silhouette, at_gt.depth, at_gt.collision);
    for (int trial = 0; trial < 30; ++trial) {
      Pose p = gt;
      // One group of DOFs at a time: position, rotation, one finger.
      const int group = trial % 7;
      if (group == 0)
        for (int i = tx; i <= tz; ++i) p[i] += rng.uniform(-15, 15);
      else if (group == 1)
        for (int i = rx; i <= rz; ++i) p[i] += rng.uniform(-0.25f, 0.25f);
      else
        for (int a = 0; a < 4; ++a) p[finger_dof(group - 2, a)] += rng.uniform(-0.6f, 0.6f);
      p = clamp_to_limits(p);
      EXPECT_LT(at_gt.total, cost.evaluate(obs, p, shape).total) << "frame " << frame << " trial " << trial;
    }
  }
}

TEST(TrackCost, GradientMatchesFiniteDifferences) {
  const auto o = counting_options(1);
  Frames f(o);
  const synth::SynthTruth t = f.render(0);
  const Observation& obs = f.obs;
  // The data term alone: the others look up the distance transform and depth image at
  // whole pixels, which finite differences cannot follow.
  CostWeights data_only;
  data_only.silhouette = data_only.depth = data_only.collision = 0;
  Cost cost(256, data_only);
  const HandShape shape{t.hand_scale, Handedness::left};
  Pose p = to_pose(t.pose);
  p[tx] += 4;
  p[rz] += 0.05f;
  p[finger_dof(2, 0)] += 0.2f;
  Matrix26 h;
  Vector26 g;
  cost.linearise(obs, p, shape, h, g);
  for (int dof :
       {static_cast<int>(tx), static_cast<int>(ty), static_cast<int>(tz), static_cast<int>(rz), finger_dof(2, 0)}) {
    const float step = dof < 3 ? 0.05f : 2e-4f;
    Pose a = p, b = p;
    a[dof] += step;
    b[dof] -= step;
    const float fd = (cost.evaluate(obs, a, shape).total - cost.evaluate(obs, b, shape).total) / (2 * step);
    // g is half the energy's gradient (E = sum w e^2, g = sum w e de).
    EXPECT_NEAR(2 * g[dof], fd, 0.05f * std::abs(fd) + 0.05f) << "dof " << dof;
  }
  EXPECT_TRUE(h.isApprox(h.transpose()));
  EXPECT_GT(h.diagonal().minCoeff(), -1e-6f);
}

}  // namespace

namespace {

TEST(TrackFit, JointsRecoverPoseAndSize) {
  for (auto side : {Handedness::left, Handedness::right})
    for (float scale : {0.9f, 1.0f, 1.1f})
      for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        const Pose p = clamp_to_limits(random_pose(200 + seed));
        const sh::HandJoints target = pose_joints(p, {scale, side});
        float got_scale = 0;
        const Pose fit = fit_to_joints(target, &got_scale, side);
        const sh::HandJoints j = pose_joints(fit, {got_scale, side});
        float worst = 0;
        for (int k = 0; k < kJoints; ++k) worst = std::max(worst, distance(j[k], target[k]));
        EXPECT_LT(worst, 3.0f) << "seed " << seed << " scale " << scale;
        EXPECT_NEAR(got_scale, scale, 0.03f * scale);
      }
}

TEST(TrackFit, GeneratorLabels) {
  // The generator's joints (another implementation of the same skeleton) fit too.
  const auto o = counting_options(60);
  const synth::SynthSequence seq(o);
  for (int frame : {0, 30, 59}) {
    const synth::SynthTruth t = seq.truth(frame);
    float s = 0;
    const Pose fit = fit_to_joints(t.joints, &s, Handedness::left);
    const sh::HandJoints j = pose_joints(fit, {s, Handedness::left});
    for (int k = 0; k < kJoints; ++k) EXPECT_LT(distance(j[k], t.joints[k]), 3.0f) << "frame " << frame;
    EXPECT_NEAR(s, t.hand_scale, 0.03f);
  }
}

TEST(TrackFilter, OneEuroSmoothsNoiseAndFollowsMotion) {
  OneEuroFilter f(1.0f, 0.02f, 1.0f, 30.0f);
  synth::Random rng(3);
  // Still hand with 2 mm jitter: the output's spread falls well below the input's.
  double in = 0, out = 0;
  for (int i = 0; i < 300; ++i) {
    const float x = 100 + rng.uniform(-2, 2);
    const float y = f(x);
    if (i >= 30) in += (x - 100) * (x - 100), out += (y - 100) * (y - 100);
  }
  EXPECT_LT(out, 0.2 * in);
  // A fast move (300 mm/s): the lag stays small once the speed is known.
  f.reset();
  float y = 0;
  for (int i = 0; i < 60; ++i) y = f(10.0f * i);
  EXPECT_NEAR(y, 590.0f, 15.0f);
}

TEST(TrackConfig, BadValuesAreNamed) {
  const CameraModel cam = camera_of(small_rig());
  TrackerConfig c;
  c.particles = kMaxParticles + 1;
  expect_error([&] { Tracker t(cam, c); }, "particles");
  c = {};
  c.generations = kMaxGenerations + 1;
  expect_error([&] { Tracker t(cam, c); }, "generations");
  c = {};
  c.icp_steps = -1;
  expect_error([&] { Tracker t(cam, c); }, "icp_steps");
  expect_error([&] { Tracker t(CameraModel{320, 240, 0, 400, 160, 120}); }, "focal");
  Tracker t(cam);
  sh::ImageU8 mask(100, 100);
  sh::ImageF32 depth(320, 240);
  expect_error([&] { t.track(mask, depth); }, "hand mask is 100x100");
}

// Pose perturbed by a translation of `mm` and a rotation of `deg` about random axes.
Pose perturbed(const Pose& p, float mm, float deg, std::uint64_t seed) {
  synth::Random rng(seed);
  Eigen::Vector3f dir(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  Eigen::Vector3f axis(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  dir = mm * dir.normalized();
  Pose q = p;
  for (int d = 0; d < 3; ++d) q[tx + d] += dir[d];
  const Eigen::Matrix3f r = Eigen::AngleAxisf(deg * 3.14159265f / 180, axis.normalized()).toRotationMatrix() *
                            hand_rotation(p[rx], p[ry], p[rz]);
  const auto a = rotation_angles(r);
  for (int d = 0; d < 3; ++d) q[rx + d] = a[d];
  return q;
}

struct RunStats {
  float mean_error = 0;  // over the frames, mm (mean of the 21 joints)
  float palm_error = 0;  // over the frames, mm
  float worst_frame = 0;
  long evaluations = 0;  // per frame
  int tracking_frames = 0;
};

// Tracks `frames` frames; start: nullptr = from nothing, else that pose (and the GT scale).
RunStats run(Frames& f, Tracker& tracker, int frames, const Pose* start, const char* label) {
  RunStats s;
  for (int i = 0; i < frames; ++i) {
    const synth::SynthTruth t = f.render(i);
    if (i == 0 && start) tracker.start_from(*start, t.hand_scale);
    const TrackResult& r = tracker.track(f.frame.mask, f.depth);
    const float e = mean_joint_error(r.joints, t.joints);
    std::printf("%s frame %2d: error %5.1f mm cost %6.1f conf %.2f state %d evals %ld\n", label, i, e, r.cost,
                r.confidence, static_cast<int>(r.state), r.cost_evaluations);
    s.mean_error += e / frames;
    s.palm_error += distance(r.joints[0], t.joints[0]) / frames;
    s.worst_frame = std::max(s.worst_frame, e);
    s.evaluations = r.cost_evaluations;
    s.tracking_frames += r.state == TrackState::tracking;
  }
  return s;
}

TEST(TrackTracker, FollowsCountingFromAPerturbedStart) {
  const auto o = counting_options(30);
  Frames f(o);
  const Pose start = perturbed(to_pose(f.sequence.truth(0).pose), 20, 15, 5);
  TrackerConfig icp = TrackerConfig::for_active_depth();
  Tracker icppso(camera_of(o.rig), icp);
  const RunStats a = run(f, icppso, 30, &start, "icppso");
  std::printf("ICPPSO: mean %.1f mm, worst frame %.1f mm, %ld evaluations per frame\n", a.mean_error, a.worst_frame,
              a.evaluations);
  EXPECT_LT(a.mean_error, 15.0f);
  EXPECT_EQ(a.tracking_frames, 30);
  // PSO at the same number of cost evaluations.
  TrackerConfig pso = TrackerConfig::for_active_depth();
  pso.kind = TrackerKind::pso;
  pso.generations = icp.generations * (1 + icp.icp_steps);
  Tracker plain(camera_of(o.rig), pso);
  const RunStats b = run(f, plain, 30, &start, "pso");
  std::printf("PSO: mean %.1f mm, worst frame %.1f mm, %ld evaluations per frame\n", b.mean_error, b.worst_frame,
              b.evaluations);
  EXPECT_EQ(b.evaluations, a.evaluations);
  EXPECT_LT(b.mean_error, 40.0f);
}

}  // namespace

namespace {

TEST(TrackTracker, FindsTheHandFromNothing) {
  const auto o = counting_options(30);
  Frames f(o);
  Tracker tracker(camera_of(o.rig), TrackerConfig::for_active_depth());
  const RunStats s = run(f, tracker, 30, nullptr, "scratch");
  std::printf("From nothing: mean %.1f mm, palm %.1f mm, %d of 30 frames tracking\n", s.mean_error, s.palm_error,
              s.tracking_frames);
  // Measured: 4.5 mm (palm 3.3), tracking from the first frame (3.1 mm before the
  // stronger search of 2026-12-14). Before the model had the heel of the hand: a near
  // miss (two fingers up found as the neighbouring pair, 28 mm) that honestly stayed
  // `searching`.
  EXPECT_LT(s.palm_error, 10.0f);
  EXPECT_LT(s.mean_error, 12.0f);
  EXPECT_EQ(tracker.result().state, TrackState::tracking);
}

// From nothing on whole sequences: Counting and Random, two backgrounds (each its own
// session: hand size, drift and key poses differ).
TEST(TrackTracker, FromNothingOnSequences) {
  struct Case {
    synth::Background background;
    synth::Motion motion;
    float bar;
  };
  // Measured: 2.1, 8.9, 3.9, 8.4 mm; before the stronger search of 2026-12-14 8.3, 8.2,
  // 19.9 (a wrong fit the search never left) and 8.1.
  const Case cases[] = {{synth::Background::b2, synth::Motion::counting, 12.0f},
                        {synth::Background::b2, synth::Motion::random, 12.0f},
                        {synth::Background::b5, synth::Motion::counting, 12.0f},
                        {synth::Background::b5, synth::Motion::random, 15.0f}};
  constexpr int kFrames = 40;
  for (const Case& c : cases) {
    auto o = counting_options(kFrames);
    o.background = c.background;
    o.motion = c.motion;
    o.hand_scale = 0;  // drawn per session
    o.seed = static_cast<std::uint64_t>(c.background) * 10 + static_cast<std::uint64_t>(c.motion);
    Frames f(o);
    Tracker tracker(camera_of(o.rig), TrackerConfig::for_active_depth());
    const std::string name = o.sequence_name();
    const RunStats s = run(f, tracker, kFrames, nullptr, name.c_str());
    std::printf("%s from nothing: mean %.1f mm, palm %.1f mm, worst frame %.1f mm, %d of %d frames tracking\n",
                name.c_str(), s.mean_error, s.palm_error, s.worst_frame, s.tracking_frames, kFrames);
    EXPECT_LT(s.mean_error, c.bar) << name;
  }
}

TEST(TrackTracker, BadInputIsReportedAndRecovered) {
  const auto o = counting_options(40);
  Frames f(o);
  Tracker tracker(camera_of(o.rig), TrackerConfig::for_active_depth());
  const sh::ImageU8 empty(o.rig.width, o.rig.height);
  const sh::ImageF32 no_depth(o.rig.width, o.rig.height);
  // Nothing yet: searching, and no crash on a mask without depth either.
  EXPECT_EQ(tracker.track(empty, f.depth).state, TrackState::searching);
  f.render(0);
  EXPECT_EQ(tracker.track(f.frame.mask, no_depth).state, TrackState::searching);
  EXPECT_EQ(tracker.result().confidence, 0.0f);
  // Tracked, then the hand leaves: lost at once (the mask is empty), then found again.
  const Pose start = to_pose(f.sequence.truth(0).pose);
  run(f, tracker, 10, &start, "before");
  EXPECT_EQ(tracker.result().state, TrackState::tracking);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(tracker.track(empty, f.depth).state, TrackState::lost);
  // Back in view: searched for afresh and found again.
  int found = -1;
  float error = 0, palm = 0;
  for (int i = 20; i < 40; ++i) {
    const synth::SynthTruth t = f.render(i);
    const TrackResult& r = tracker.track(f.frame.mask, f.depth);
    EXPECT_NE(r.state, TrackState::searching) << "frame " << i;  // lost until found again
    if (r.state == TrackState::tracking && found < 0) found = i;
    if (i >= 35) error += mean_joint_error(r.joints, t.joints) / 5, palm += distance(r.joints[0], t.joints[0]) / 5;
  }
  std::printf("re-entered at frame 20, tracking again from frame %d; frames 35-39: error %.1f mm, palm %.1f mm\n",
              found, error, palm);
  EXPECT_GE(found, 20);   // measured: from frame 21
  EXPECT_LT(palm, 8.0f);  // measured 1.9 mm (all joints 3.2 mm)
  EXPECT_LT(error, 8.0f);
  // reset() goes back to searching.
  tracker.reset();
  EXPECT_EQ(tracker.track(empty, f.depth).state, TrackState::searching);
}

TEST(TrackTracker, SameSeedSameResult) {
  const auto o = counting_options(3);
  Frames f(o);
  TrackerConfig c;
  Tracker a(camera_of(o.rig), c), b(camera_of(o.rig), c);
  c.seed = 2;
  Tracker other(camera_of(o.rig), c);
  f.render(2);
  // From a start pose (the swarm's draws decide the result; a search's deterministic
  // hypotheses can win whatever the seed).
  const Pose start = perturbed(to_pose(f.sequence.truth(2).pose), 10, 5, 3);
  for (Tracker* t : {&a, &b, &other}) t->start_from(start, 1.0f);
  const TrackResult ra = a.track(f.frame.mask, f.depth), rb = b.track(f.frame.mask, f.depth);
  EXPECT_EQ(ra.pose, rb.pose);
  EXPECT_NE(other.track(f.frame.mask, f.depth).pose, ra.pose);
}

// The next frame's stereo matches the hand's box grown by the margin; the whole image
// when there is no hand or when the hand comes within region_edge of an edge of the
// region that is not the image's.
TEST(HandPipeline, TheStereoRegionFollowsTheHand) {
  synth::SynthOptions o;
  o.rig.width = 320, o.rig.height = 240;
  o.rig.fx = o.rig.fy = 411.4f;
  o.rig.cx = 159.2f, o.rig.cy = 125.2f;
  sh::StereoConfig c;
  c.width = 320, c.height = 240, c.min_disparity = 16, c.num_disparities = 64;
  const int m = sh::HandPipeline::region_margin, e = sh::HandPipeline::region_edge;
  ASSERT_LT(e, m);
  const sh::Rect whole = sh::Rect::whole(320, 240);
  const sh::ImageF32 disparity(320, 240, 1, 40.0f);
  auto hand = [](const sh::Rect& box) {
    sh::ImageU8 mask(320, 240);
    for (int y = box.y0; y < box.y1; ++y)
      for (int x = box.x0; x < box.x1; ++x) mask.at(x, y) = 255;
    return mask;
  };
  const sh::Rect box{140, 100, 180, 140};
  const sh::Rect grown{box.x0 - m, box.y0 - m, box.x1 + m, box.y1 + m};
  for (const auto kind : {sh::StereoKind::constrained, sh::StereoKind::traditional}) {
    sh::HandPipeline pipeline(o.rig, c, kind, sh::SkinModel::generic(), {});
    EXPECT_EQ(pipeline.stereo_region(), whole);
    pipeline.follow_hand(hand(box), disparity);
    EXPECT_EQ(pipeline.stereo_region(), grown);
    // Moving by up to margin - edge keeps to a region; coming nearer than `edge` to any of
    // the four sides gives the whole image.
    const int step = m - e;
    for (const sh::Rect moved :
         {sh::Rect{box.x0 - step, box.y0, box.x1, box.y1}, sh::Rect{box.x0, box.y0 - step, box.x1, box.y1},
          sh::Rect{box.x0, box.y0, box.x1 + step, box.y1}, sh::Rect{box.x0, box.y0, box.x1, box.y1 + step}}) {
      pipeline.follow_hand(hand(box), disparity);
      pipeline.follow_hand(hand(moved), disparity);
      EXPECT_NE(pipeline.stereo_region(), whole) << moved.x0 << " " << moved.y0 << " " << moved.x1 << " " << moved.y1;
    }
    for (const sh::Rect moved :
         {sh::Rect{box.x0 - step - 1, box.y0, box.x1, box.y1}, sh::Rect{box.x0, box.y0 - step - 1, box.x1, box.y1},
          sh::Rect{box.x0, box.y0, box.x1 + step + 1, box.y1}, sh::Rect{box.x0, box.y0, box.x1, box.y1 + step + 1}}) {
      pipeline.follow_hand(hand(box), disparity);
      pipeline.follow_hand(hand(moved), disparity);
      EXPECT_EQ(pipeline.stereo_region(), whole) << moved.x0 << " " << moved.y0 << " " << moved.x1 << " " << moved.y1;
    }
    pipeline.follow_hand(hand({290, 210, 310, 230}), disparity);  // clamped to the image
    EXPECT_EQ(pipeline.stereo_region(), (sh::Rect{290 - m, 210 - m, 320, 240}));
    pipeline.follow_hand(hand({300, 220, 320, 240}), disparity);  // at the image's edge: not cut
    EXPECT_EQ(pipeline.stereo_region(), (sh::Rect{300 - m, 220 - m, 320, 240}));
    pipeline.follow_hand(sh::ImageU8(320, 240), disparity);  // no hand
    EXPECT_EQ(pipeline.stereo_region(), whole);
  }
}

// The pipeline hands its pulls to the constrained stereo: without them the
// disparities differ.
TEST(HandPipeline, PassesThePullsToTheConstrainedStereo) {
  synth::SynthOptions o;
  o.background = synth::Background::b2;
  o.rig.width = 160, o.rig.height = 120;
  o.rig.fx = o.rig.fy = 205.7f;
  o.rig.cx = 79.6f, o.rig.cy = 62.6f;
  o.frames = 1;
  synth::SynthSource source(o);
  const sh::StereoFrame* f = source.next();
  sh::StereoConfig c;
  c.width = 160, c.height = 120, c.min_disparity = 16, c.num_disparities = 64;
  sh::HandPipeline paper(o.rig, c, sh::StereoKind::constrained, sh::SkinModel::generic(), {});
  sh::HandPipeline free(o.rig, c, sh::StereoKind::constrained, sh::SkinModel::generic(), {}, Handedness::left,
                        {.alpha = 0.0f, .beta = 0.0f, .hold = 0.0f});
  paper.skin(f->left);
  free.skin(f->left);
  const sh::ImageF32& a = paper.disparity(f->left, f->right);
  const sh::ImageF32& b = free.disparity(f->left, f->right);
  int differ = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) differ += a.pixels[i] != b.pixels[i];
  EXPECT_GT(differ, 100);
}

}  // namespace

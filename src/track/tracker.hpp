#pragma once
#include <array>
#include <cstdint>
#include <optional>

#include "core/hand_joints.hpp"
#include "track/cost.hpp"
#include "track/hand_model.hpp"
#include "track/observation.hpp"
#include "track/shape_calibration.hpp"

namespace sh {
class BufferList;
}

namespace sh::track {

constexpr int kMaxParticles = 64;
constexpr int kMaxGenerations = 64;
// The search's hand hypotheses (per hand): 4 palm normals x 16 turns x 3 finger shapes,
// and the last guess.
constexpr int kMaxHypotheses = 4 * 16 * 3 + 1;

enum class TrackerKind { pso, icppso };

struct TrackerConfig {
  using Kind = TrackerKind;
  Kind kind = Kind::icppso;
  // The default budget: about 10 ms per frame on one desktop core (bench_track); on the
  // synthetic test sequence more particles or ICP steps bought no accuracy.
  int particles = 16;
  int generations = 8;
  int icp_steps = 1;  // per particle and generation (ICPPSO)
  // While searching (no pose to start from): the search's hypotheses seed a swarm.
  int search_particles = 16, search_generations = 12;
  // Per search hypothesis: rigid Gauss-Newton steps; the best search_keep then pick finger
  // shapes and get search_full_steps on all DOFs. Rigid steps and kept hypotheses both pay
  // (PERFORMANCE.md, search from nothing); the swarm's generations beyond 12 did not. 16
  // kept: the many-start benchmarks cannot tell it from 10, but the main job's start on
  // the colour-guided depth needs the 14th best (PERFORMANCE.md, "The search from
  // nothing"). At most search_particles: each kept one seeds a particle.
  int search_rigid_steps = 4, search_keep = 16, search_full_steps = 3;
  bool search_scales = true;  // the search also fits the hand's size
  // The user's hand shape is refined on every well-fitted frame (shape_calibration.hpp).
  bool calibrate = true;
  std::uint64_t seed = 1;
  int max_points = 256;  // sub-sampled hand points per frame
  CostWeights weights;
  float lm_damping = 0.5f;  // Levenberg-Marquardt: fraction of the diagonal added
  // Particles start this far (one sigma) around the previous pose.
  float spread_mm = 6.0f, spread_rotation = 0.06f, spread_finger = 0.15f;
  float start_scale = 1.0f;  // hand size assumed when starting from nothing (no calibration)
  // Loss: the square root of the cost (about the mean misfit, mm) above lost_rms_mm, or
  // the palm moving more than max_motion_mm in one frame, for lost_after frames in a row.
  // A search ends when it fits within found_rms_mm. The defaults are for stereo depth,
  // the project's input: a good fit gives 1.6-3.5 mm on the synthetic sequences'
  // constrained stereo (4.5-5 on STB's), so a search that stops only below 1.9 mm
  // searches on and on. For active depth see for_active_depth().
  float lost_rms_mm = 7.0f, found_rms_mm = 3.0f, max_motion_mm = 60.0f;
  int lost_after = 3;
  // One Euro filter on the joints (Casiez et al. 2012); off: smoothed = joints.
  bool smoothing = true;
  float min_cutoff_hz = 1.5f, beta = 0.02f, derivative_cutoff_hz = 1.0f, frame_rate = 30.0f;

  void validate() const;  // throws sh::Error naming the bad value
  // For clean active depth (a ToF or structured-light sensor, the synthetic GT depth): a
  // good fit gives 1.3-1.5 mm there and wrong ones that look alike (hand flipped,
  // fingers swapped) 1.9-5 mm, so the stereo thresholds would accept those; the depth is
  // exact, so spheres may lie only 10 mm in front of it.
  static TrackerConfig for_active_depth();
  // The paper's PSO at this configuration's budget: each ICP step is one cost
  // evaluation, so PSO gets that many more generations, tracking and searching.
  TrackerConfig as_pso() const;
};

enum class TrackState { searching, tracking, lost };

struct TrackResult {
  Pose pose{};
  HandShape shape;  // size, handedness and proportions the pose was fitted with
  HandJoints joints{};
  HandJoints smoothed{};
  float cost = 0;
  float confidence = 0;  // 0..1
  TrackState state = TrackState::searching;
  long cost_evaluations = 0;  // this frame's
};

// One Euro filter of one value at a fixed rate.
class OneEuroFilter {
 public:
  OneEuroFilter() = default;
  OneEuroFilter(float min_cutoff_hz, float beta, float derivative_cutoff_hz, float rate_hz);
  float operator()(float x);
  void reset() { started_ = false; }

 private:
  float min_cutoff_ = 1, beta_ = 0, derivative_cutoff_ = 1, rate_ = 30;
  float x_ = 0, dx_ = 0;
  bool started_ = false;
};

class Tracker {
 public:
  // `side`: the hand it tracks; none: the search tries both and keeps the better.
  explicit Tracker(const CameraModel& camera, const TrackerConfig& config = {},
                   std::optional<Handedness> side = std::nullopt);
  // One frame (mask 255 = hand, depth in mm, <= 0 none). Never allocates.
  const TrackResult& track(const ImageU8& mask, const ImageF32& depth_mm);
  void account(BufferList& buffers) const;
  // E.g. from labels; the side only where the tracker's is not fixed.
  void start_from(const Pose& pose, float scale, std::optional<Handedness> side = std::nullopt);
  void reset();  // back to searching; the user's hand shape stays
  // The user's hand (size and proportions; e.g. a saved calibration): the search starts
  // from it.
  void set_user_shape(const HandShape& shape);
  const HandShape& user_shape() const { return user_; }
  const TrackResult& result() const { return result_; }
  const TrackerConfig& config() const { return config_; }

 private:
  float evaluate(const Pose& p);
  void note(int particle, const Pose& p, float cost);
  void seed_around(const Pose& centre, int first, int count, float widen);
  void search_both_hands();
  void search(bool with_previous);
  // The search's phases (tracker.cpp): each works on hypotheses_ and hypothesis_cost_.
  int orientation_hypotheses();
  int add_orientation(const Eigen::Vector3f& palm, const Eigen::Vector3f& up, const Eigen::Vector3f& normal, int n);
  int keep_distinct(int n);
  void try_hand_shapes(int keep);
  void try_finger_shapes(int keep);
  void search_scale(int keep);
  bool points_away_from_fingers(const Eigen::Vector3f& palm, const Eigen::Vector3f& finger) const;
  void optimise();
  // A damped Gauss-Newton step from normal equations h, g (rigid: position and rotation
  // only); false if it failed.
  bool step(Pose& p, Matrix26 h, const Vector26& g, float damping, bool rigid) const;
  float gauss_newton(Pose& p);                   // one step; the cost before it
  float refine(Pose& p, int steps, bool rigid);  // Levenberg-Marquardt; the cost at the end
  void pso_move();
  int particle_count() const;
  void finish(const Pose& pose, float cost, TrackState state);

  CameraModel camera_;
  TrackerConfig config_;
  std::optional<Handedness> fixed_side_;
  HandShape shape_;  // what the current fit uses
  HandShape user_;   // the user's hand as learnt from close fits (or loaded): searches start from it
  bool user_known_ = false;
  Observation obs_;
  Cost cost_;
  ShapeCalibrator calibrator_;
  std::array<Pose, kMaxParticles> x_, v_, best_;
  std::array<float, kMaxParticles> best_cost_;
  std::array<Pose, kMaxHypotheses> hypotheses_;
  std::array<float, kMaxHypotheses> hypothesis_cost_;
  Pose global_{};
  float global_cost_ = 0;
  std::uint64_t frame_ = 0, draws_ = 0;
  TrackState state_ = TrackState::searching;
  Pose previous_{};
  bool have_previous_ = false;  // previous_ holds a pose to start from (tracking or search)
  int bad_frames_ = 0;
  long evaluations_ = 0;
  std::array<OneEuroFilter, 3 * kJoints> filters_;
  TrackResult result_;

  float uniform();
  float gaussian();
};

// Inverse kinematics: the pose and hand size whose joints lie nearest the given ones.
Pose fit_to_joints(const HandJoints& joints, float* scale, Handedness side);

}  // namespace sh::track

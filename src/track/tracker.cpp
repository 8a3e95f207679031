#include "track/tracker.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/error.hpp"

namespace sh::track {
namespace {

// PSO with Clerc's constriction factor; c1, c2 as in Oikonomidis et al. (BMVC 2011).
constexpr float kC1 = 2.8f, kC2 = 1.3f;
const float kChi = [] {
  const float phi = kC1 + kC2;
  return 2.0f / std::abs(2.0f - phi - std::sqrt(phi * phi - 4.0f * phi));
}();

// The palm centre lies about half the palm's thickness (12.5 mm) behind its surface.
constexpr float kPalmDepth = 12.5f;

std::uint64_t mix(std::uint64_t x) {  // splitmix64's finaliser
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

void require(bool ok, const char* what, double value) {
  if (ok) return;
  std::string m = "tracker: ";
  m += what;
  m += "; got ";
  m += std::to_string(value);
  throw Error(m);
}

Eigen::Vector3f palm_of(const Pose& p) { return {p[tx], p[ty], p[tz]}; }

}  // namespace

void TrackerConfig::validate() const {
  require(particles >= 2 && particles <= kMaxParticles, "particles must lie in 2 .. kMaxParticles (64)", particles);
  require(generations >= 1 && generations <= kMaxGenerations, "generations must lie in 1 .. kMaxGenerations (64)",
          generations);
  require(search_particles >= 2 && search_particles <= kMaxParticles,
          "search_particles must lie in 2 .. kMaxParticles (64)", search_particles);
  require(search_generations >= 1 && search_generations <= kMaxGenerations,
          "search_generations must lie in 1 .. kMaxGenerations (64)", search_generations);
  require(icp_steps >= 0 && icp_steps <= 10, "icp_steps must lie in 0 .. 10", icp_steps);
  require(max_points >= 16, "max_points must be at least 16", max_points);
  require(lm_damping >= 0, "lm_damping must not be negative", lm_damping);
  require(start_scale >= 0.5f && start_scale <= 1.5f, "start_scale must lie in 0.5 .. 1.5", start_scale);
  require(lost_rms_mm > 0, "lost_rms_mm must be positive", lost_rms_mm);
  require(found_rms_mm > 0, "found_rms_mm must be positive", found_rms_mm);
  require(max_motion_mm > 0, "max_motion_mm must be positive", max_motion_mm);
  require(lost_after >= 1, "lost_after must be at least 1", lost_after);
  require(min_cutoff_hz > 0 && derivative_cutoff_hz > 0, "filter cut-offs must be positive",
          std::min(min_cutoff_hz, derivative_cutoff_hz));
  require(beta >= 0, "filter beta must not be negative", beta);
  require(frame_rate > 0, "frame_rate must be positive", frame_rate);
}

OneEuroFilter::OneEuroFilter(float min_cutoff_hz, float beta, float derivative_cutoff_hz, float rate_hz)
    : min_cutoff_(min_cutoff_hz), beta_(beta), derivative_cutoff_(derivative_cutoff_hz), rate_(rate_hz) {}

float OneEuroFilter::operator()(float x) {
  // alpha = 1 / (1 + tau / T), tau = 1 / (2 pi f_c), T = 1 / rate.
  auto alpha = [&](float cutoff) { return 1.0f / (1.0f + rate_ / (2.0f * std::numbers::pi_v<float> * cutoff)); };
  if (!started_) {
    started_ = true;
    x_ = x;
    dx_ = 0;
    return x;
  }
  const float a_d = alpha(derivative_cutoff_);
  dx_ += a_d * ((x - x_) * rate_ - dx_);
  const float a = alpha(min_cutoff_ + beta_ * std::abs(dx_));
  x_ += a * (x - x_);
  return x_;
}

Tracker::Tracker(const CameraModel& camera, const TrackerConfig& config, Handedness side)
    : camera_(camera), config_((config.validate(), config)), shape_{config.start_scale, side},
      obs_(camera, config.max_points), cost_(config.max_points, config.weights) {
  filters_.fill(OneEuroFilter(config.min_cutoff_hz, config.beta, config.derivative_cutoff_hz, config.frame_rate));
}

// Counter-based draws: a hash of (seed, frame, draw number), reproducible from the seed.
float Tracker::uniform() {
  const std::uint64_t h = mix(config_.seed ^ mix(frame_ ^ mix(draws_++)));
  return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
}

float Tracker::gaussian() {  // Box-Muller
  const float u = 1.0f - uniform(), v = uniform();
  return std::sqrt(-2.0f * std::log(u)) * std::cos(2.0f * std::numbers::pi_v<float> * v);
}

float Tracker::evaluate(const Pose& p) {
  ++evaluations_;
  return cost_.evaluate(obs_, p, shape_).total;
}

void Tracker::note(int particle, const Pose& p, float cost) {
  if (cost < best_cost_[particle]) best_cost_[particle] = cost, best_[particle] = p;
  if (cost < global_cost_) global_cost_ = cost, global_ = p;
}

void Tracker::seed_around(const Pose& centre, int first, int count, float widen) {
  for (int i = first; i < first + count; ++i) {
    Pose p = centre;
    if (i > first)  // the first keeps the centre itself
      for (int d = 0; d < kDofs; ++d) {
        const float sigma = d < 3 ? config_.spread_mm : d < 6 ? config_.spread_rotation : config_.spread_finger;
        p[d] += widen * sigma * gaussian();
      }
    x_[i] = clamp_to_limits(p);
  }
}

// From nothing: the palm from the distance transform, the fingers along the points'
// main axis, the palm's normal either the points' least axis (a flat hand) or the view
// ray (bent fingers spoil the least axis; STB's hands mostly face the camera), each with
// both signs; turned a little in the palm's plane; fingers open or bent.
void Tracker::seed_from_observation(int first, int count) {
  const Eigen::Vector3f ray = obs_.palm_surface().normalized();
  const Eigen::Vector3f palm = obs_.palm_surface() + kPalmDepth * shape_.scale * ray;
  const Eigen::Matrix3f axes = obs_.axes();
  constexpr int kHypotheses = 8;
  for (int i = first; i < first + count; ++i) {
    const int h = (i - first) % kHypotheses;
    Eigen::Vector3f up = (h & 1 ? -1.0f : 1.0f) * axes.col(0);
    const Eigen::Vector3f least = h & 4 ? Eigen::Vector3f(ray - ray.dot(up) * up) : axes.col(2);
    const Eigen::Vector3f normal = (h & 2 ? -1.0f : 1.0f) * least.normalized();
    const float turn = (i - first) < kHypotheses ? 0.0f : 0.3f * gaussian();
    up = Eigen::AngleAxisf(turn, normal) * up;
    Eigen::Matrix3f r;
    r.col(1) = up;
    r.col(2) = normal;
    r.col(0) = up.cross(normal);
    const std::array<float, 3> angles = rotation_angles(r);
    Pose p{};
    const float jitter = (i - first) < kHypotheses ? 0.0f : 1.0f;
    for (int d = 0; d < 3; ++d) p[d] = palm[d] + jitter * config_.spread_mm * gaussian();
    for (int d = 0; d < 3; ++d) p[rx + d] = angles[d];
    // Fingers open, or bent anywhere (half the swarm) since the count is unknown.
    const float bend = (i - first) % 2 ? 0.6f : 0.1f;
    for (int d = first_finger_dof; d < kDofs; ++d) p[d] = jitter * bend * std::abs(gaussian());
    x_[i] = clamp_to_limits(p);
  }
}

// Damped Gauss-Newton on one particle; each linearisation also gives the cost there.
void Tracker::icp_steps(Pose& p, int particle) {
  Matrix26 h;
  Vector26 g;
  for (int k = 0; k < config_.icp_steps; ++k) {
    ++evaluations_;
    note(particle, p, cost_.linearise(obs_, p, shape_, h, g).total);
    // A small floor keeps DOFs that nothing observes (hidden fingers) in place.
    const Vector26 diag = h.diagonal();
    for (int d = 0; d < kDofs; ++d) h(d, d) += config_.lm_damping * diag[d] + 1e-3f;
    const Vector26 step = -h.ldlt().solve(g);
    if (!step.allFinite()) return;
    for (int d = 0; d < kDofs; ++d) p[d] += step[d];
    p = clamp_to_limits(p);
  }
}

int Tracker::particle_count() const {
  return state_ == TrackState::tracking ? config_.particles : config_.search_particles;
}

void Tracker::pso_move() {
  for (int i = 0; i < particle_count(); ++i) {
    for (int d = 0; d < kDofs; ++d) {
      const float r1 = uniform(), r2 = uniform();
      v_[i][d] = kChi * (v_[i][d] + kC1 * r1 * (best_[i][d] - x_[i][d]) + kC2 * r2 * (global_[d] - x_[i][d]));
      x_[i][d] += v_[i][d];
    }
    x_[i] = clamp_to_limits(x_[i]);
  }
}

void Tracker::optimise() {
  const int n = particle_count();
  global_cost_ = 1e30f;
  for (int i = 0; i < n; ++i) {
    best_cost_[i] = 1e30f;
    v_[i].fill(0);
  }
  const int steps = config_.kind == TrackerKind::icppso ? config_.icp_steps : 0;
  const int generations = state_ == TrackState::tracking ? config_.generations : config_.search_generations;
  for (int gen = 0; gen < generations; ++gen) {
    if (gen > 0) pso_move();
    for (int i = 0; i < n; ++i) {
      if (steps > 0) icp_steps(x_[i], i);
      note(i, x_[i], evaluate(x_[i]));
    }
  }
}

const TrackResult& Tracker::track(const ImageU8& mask, const ImageF32& depth_mm) {
  ++frame_;
  draws_ = 0;
  evaluations_ = 0;
  obs_.set(mask, depth_mm);
  if (!obs_.has_hand()) {
    // Nothing to fit: a hand that was tracked is lost; the next one is searched for.
    const TrackState s = state_ == TrackState::searching ? TrackState::searching : TrackState::lost;
    state_ = s;
    have_previous_ = false;
    bad_frames_ = 0;
    finish(result_.pose, 0, s);
    result_.confidence = 0;
    return result_;
  }
  const int n = particle_count();
  const bool tracking = state_ == TrackState::tracking;
  if (tracking) {
    seed_around(previous_, 0, n, 1.0f);
  } else if (have_previous_) {
    // Refine the last frame's best guess, and keep looking afresh.
    seed_around(previous_, 0, n / 2, 2.0f);
    seed_from_observation(n / 2, n - n / 2);
  } else {
    seed_from_observation(0, n);
  }
  optimise();

  const float rms = std::sqrt(std::max(global_cost_, 0.0f));
  const bool fits = rms <= (tracking ? config_.lost_rms_mm : config_.found_rms_mm);
  const bool jumped = tracking && (palm_of(global_) - palm_of(previous_)).norm() > config_.max_motion_mm;
  if (tracking) {
    bad_frames_ = fits && !jumped ? 0 : bad_frames_ + 1;
    if (!jumped) previous_ = global_;
    if (bad_frames_ >= config_.lost_after) {
      state_ = TrackState::lost;
      have_previous_ = false;
      bad_frames_ = 0;
    }
  } else {
    previous_ = global_;
    have_previous_ = true;
    if (fits) {
      state_ = TrackState::tracking;
      bad_frames_ = 0;
      for (OneEuroFilter& f : filters_) f.reset();
    }
  }
  finish(global_, global_cost_, state_);
  // About 1 at a perfect fit, 0.5 at half the loss threshold.
  const float x = rms / (0.5f * config_.lost_rms_mm);
  result_.confidence = std::exp(-0.6931472f * x * x);
  return result_;
}

void Tracker::finish(const Pose& pose, float cost, TrackState state) {
  result_.pose = pose;
  result_.scale = shape_.scale;
  result_.joints = pose_joints(pose, shape_);
  result_.cost = cost;
  result_.state = state;
  result_.cost_evaluations = evaluations_;
  for (int j = 0; j < kJoints; ++j)
    for (int c = 0; c < 3; ++c)
      result_.smoothed[j][c] = config_.smoothing ? filters_[3 * j + c](result_.joints[j][c]) : result_.joints[j][c];
}

void Tracker::start_from(const Pose& pose, float scale) {
  require(scale >= 0.5f && scale <= 1.5f, "start scale must lie in 0.5 .. 1.5", scale);
  shape_.scale = scale;
  previous_ = clamp_to_limits(pose);
  have_previous_ = true;
  state_ = TrackState::tracking;
  bad_frames_ = 0;
  for (OneEuroFilter& f : filters_) f.reset();
}

void Tracker::reset() {
  state_ = TrackState::searching;
  have_previous_ = false;
  bad_frames_ = 0;
  shape_.scale = config_.start_scale;
  for (OneEuroFilter& f : filters_) f.reset();
}

Pose fit_to_joints(const HandJoints& joints, float* scale, Handedness side) {
  // The palm centre and the five finger bases are rigid: a similarity transform
  // (Umeyama's least squares) gives position, rotation and size; then Levenberg-Marquardt on all 27.
  constexpr int kRigid[6] = {0, 1, 5, 9, 13, 17};
  const float mirror = side == Handedness::left ? 1.0f : -1.0f;
  Eigen::Vector3f src_mean = Eigen::Vector3f::Zero(), dst_mean = Eigen::Vector3f::Zero();
  std::array<Eigen::Vector3f, 6> src, dst;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3f q = rigid_palm_points()[i];
    src[i] = Eigen::Vector3f(mirror * q.x(), q.y(), q.z());
    dst[i] = Eigen::Vector3f(joints[kRigid[i]][0], joints[kRigid[i]][1], joints[kRigid[i]][2]);
    src_mean += src[i] / 6;
    dst_mean += dst[i] / 6;
  }
  Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
  float src_var = 0;
  for (int i = 0; i < 6; ++i) {
    cov += (dst[i] - dst_mean) * (src[i] - src_mean).transpose();
    src_var += (src[i] - src_mean).squaredNorm();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3f> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3f sign(1, 1, 1);
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) sign.z() = -1;
  const Eigen::Matrix3f r = svd.matrixU() * sign.asDiagonal() * svd.matrixV().transpose();
  float s = svd.singularValues().dot(sign) / src_var;
  const std::array<float, 3> angles = rotation_angles(r);
  Pose p{};
  for (int d = 0; d < 3; ++d) p[tx + d] = joints[0][d], p[rx + d] = angles[d];
  // The finger angles start half-way into their range so that no finger starts at a
  // limit where the gradient of a bent finger can vanish.
  for (int d = first_finger_dof; d < kDofs; ++d) p[d] = std::clamp(0.3f, pose_lower()[d], pose_upper()[d]);

  using Matrix27 = Eigen::Matrix<float, 27, 27>;
  using Vector27 = Eigen::Matrix<float, 27, 1>;
  auto misfit = [&](const Pose& pose, float size) {
    const HandJoints j = pose_joints(pose, {size, side});
    float e = 0;
    for (int k = 0; k < kJoints; ++k)
      for (int c = 0; c < 3; ++c) e += (j[k][c] - joints[k][c]) * (j[k][c] - joints[k][c]);
    return e;
  };
  float error = misfit(p, s), lambda = 1e-2f;
  for (int it = 0; it < 100 && error > 1e-6f; ++it) {
    JointJacobians jac;
    const HandJoints j = pose_joints(p, {s, side}, &jac);
    Matrix27 h = Matrix27::Zero();
    Vector27 g = Vector27::Zero();
    for (int k = 0; k < kJoints; ++k) {
      const PointDofs d = point_dofs(joint_finger(k), joint_bone(k));
      Eigen::Matrix<float, 3, 27> row = Eigen::Matrix<float, 3, 27>::Zero();
      for (int c = 0; c < d.count; ++c) row.col(d.dof[c]) = jac.d[k].col(c);
      row.col(26) = jac.d_scale[k];
      const Eigen::Vector3f e(j[k][0] - joints[k][0], j[k][1] - joints[k][1], j[k][2] - joints[k][2]);
      h += row.transpose() * row;
      g += row.transpose() * e;
    }
    Matrix27 a = h;
    for (int d = 0; d < 27; ++d) a(d, d) += lambda * h(d, d) + 1e-6f;
    const Vector27 step = -a.ldlt().solve(g);
    Pose q = p;
    for (int d = 0; d < kDofs; ++d) q[d] += step[d];
    q = clamp_to_limits(q);
    const float qs = std::clamp(s + step[26], 0.5f, 1.5f);
    const float qe = misfit(q, qs);
    if (qe < error) {
      p = q, s = qs, error = qe;
      lambda = std::max(lambda * 0.3f, 1e-6f);
    } else {
      lambda *= 10;
      if (lambda > 1e6f) break;
    }
  }
  if (scale) *scale = s;
  return p;
}

}  // namespace sh::track

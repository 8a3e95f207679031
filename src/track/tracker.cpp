#include "track/tracker.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>
#include <string>

#include "core/buffer_list.hpp"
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

Eigen::Vector3f palm_of(const Pose& p) {
  return {p[tx], p[ty], p[tz]};
}

// Finger shapes the search tries one finger at a time (base, middle, distal flexion;
// the thumb base flexion, abduction, middle, distal): extended, half bent, curled into a
// fist (MCP 85, PIP 100, DIP 57 degrees), bent at the base only, hooked (bent at the
// middle joints only). The thumb: out, half bent, across the palm, tucked beside the
// index, bent at its tip.
constexpr int kFingerStates = 5;
constexpr float kFingerShape[kFingerStates][3] = {
    {0.05f, 0.05f, 0.05f}, {0.7f, 0.9f, 0.5f}, {1.48f, 1.75f, 1.0f}, {1.3f, 0.1f, 0.1f}, {0.0f, 1.5f, 1.0f}};
constexpr float kThumbShape[kFingerStates][4] = {{-0.15f, 0.6f, 0.05f, 0.05f},
                                                 {0.3f, 0.35f, 0.35f, 0.4f},
                                                 {0.85f, 0.3f, 0.6f, 0.6f},
                                                 {0.4f, -0.1f, 0.2f, 0.2f},
                                                 {0.1f, 0.5f, 0.6f, 1.0f}};

void set_finger(Pose& p, int finger, int state) {
  if (finger == 4) {
    for (int a = 0; a < 4; ++a) p[finger_dof(4, a)] = kThumbShape[state][a];
    return;
  }
  p[finger_dof(finger, 0)] = kFingerShape[state][0];
  // Extended fingers fan out from the middle finger; curled ones lie side by side.
  p[finger_dof(finger, 1)] = state == 0 ? 0.08f * (static_cast<float>(finger) - 1.5f) : 0.0f;
  p[finger_dof(finger, 2)] = kFingerShape[state][1];
  p[finger_dof(finger, 3)] = kFingerShape[state][2];
}

// Whole-hand shapes (each finger's state above, little .. thumb) tried on the kept
// orientations: open, half closed, fist, pointing, two, three and four fingers up,
// thumb up, index and thumb out.
constexpr int kHandShapes = 9;
constexpr std::int8_t kHandShape[kHandShapes][kFingers] = {{0, 0, 0, 0, 0}, {1, 1, 1, 1, 1}, {2, 2, 2, 2, 2},
                                                           {2, 2, 2, 0, 2}, {2, 2, 0, 0, 2}, {2, 0, 0, 0, 2},
                                                           {0, 0, 0, 0, 2}, {2, 2, 2, 2, 0}, {2, 2, 2, 0, 0}};

// Whole-hand finger states the search's orientations are tried with: open, fist and hooked.
// With open and half bent only, a hand showing two fingers cost more at its own
// orientation (the open fingers off the mask) than at wrong ones that hid them; hooked
// measured better than half bent as the third (PERFORMANCE.md, search from nothing).
constexpr int kSearchShapes[] = {0, 2, 4};
// In-plane turns tried per palm normal while searching.
constexpr int kSearchTurns = 16;
static_assert(4 * kSearchTurns * static_cast<int>(std::size(kSearchShapes)) + 1 <= kMaxHypotheses);
// Hypotheses kept by the search differ in orientation by at least this (radians).
constexpr float kDistinctTurn = 0.6f;
constexpr float kTwoPi = 2.0f * std::numbers::pi_v<float>;
// Close fits after which the learnt size is trusted to narrow the size search.
constexpr int kFramesToKnowTheUser = 20;

// Whether two poses' orientations differ by more than kDistinctTurn.
bool turned_apart(const Pose& a, const Pose& b) {
  const Eigen::Matrix3f r = hand_rotation(a[rx], a[ry], a[rz]).transpose() * hand_rotation(b[rx], b[ry], b[rz]);
  return r.trace() < 1.0f + 2.0f * std::cos(kDistinctTurn);
}

}  // namespace

void TrackerConfig::validate() const {
  require(particles >= 2 && particles <= kMaxParticles, "particles must lie in 2 .. kMaxParticles (64)", particles);
  require(generations >= 1 && generations <= kMaxGenerations, "generations must lie in 1 .. kMaxGenerations (64)",
          generations);
  require(search_particles >= 2 && search_particles <= kMaxParticles,
          "search_particles must lie in 2 .. kMaxParticles (64)", search_particles);
  require(search_generations >= 1 && search_generations <= kMaxGenerations,
          "search_generations must lie in 1 .. kMaxGenerations (64)", search_generations);
  require(search_rigid_steps >= 0 && search_rigid_steps <= 10, "search_rigid_steps must lie in 0 .. 10",
          search_rigid_steps);
  require(search_full_steps >= 0 && search_full_steps <= 10, "search_full_steps must lie in 0 .. 10",
          search_full_steps);
  require(search_keep >= 1 && search_keep <= search_particles, "search_keep must lie in 1 .. search_particles",
          search_keep);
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

TrackerConfig TrackerConfig::for_active_depth() {
  TrackerConfig c;
  c.lost_rms_mm = 5.0f;
  c.found_rms_mm = 2.5f;
  c.weights.data_cap_mm = 1e9f;
  c.weights.depth_margin_mm = 10.0f;
  return c;
}

TrackerConfig TrackerConfig::as_pso() const {
  TrackerConfig c = *this;
  c.kind = Kind::pso;
  if (kind == Kind::icppso) {
    c.generations = generations * (1 + icp_steps);
    c.search_generations = search_generations * (1 + icp_steps);
  }
  return c;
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

Tracker::Tracker(const CameraModel& camera, const TrackerConfig& config, std::optional<Handedness> side)
    : camera_(camera),
      config_(validated(config)),
      fixed_side_(side),
      shape_{config.start_scale, side.value_or(Handedness::left), {}},
      user_(shape_),
      obs_(camera, config.max_points),
      cost_(config.max_points, config.weights) {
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
  if (cost < best_cost_[particle]) {
    best_cost_[particle] = cost;
    best_[particle] = p;
  }
  if (cost < global_cost_) {
    global_cost_ = cost;
    global_ = p;
  }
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

bool Tracker::step(Pose& p, Matrix26 h, const Vector26& g, float damping, bool rigid) const {
  // A small floor keeps DOFs that nothing observes (hidden fingers) in place.
  const Vector26 diag = h.diagonal();
  for (int d = 0; d < kDofs; ++d) h(d, d) += damping * diag[d] + 1e-3f;
  Vector26 delta = Vector26::Zero();
  if (rigid)
    delta.head<6>() = -h.topLeftCorner<6, 6>().ldlt().solve(g.head<6>());
  else
    delta = -h.ldlt().solve(g);
  if (!delta.allFinite()) return false;
  for (int d = 0; d < kDofs; ++d) p[d] += delta[d];
  p = clamp_to_limits(p);
  return true;
}

float Tracker::gauss_newton(Pose& p) {
  Matrix26 h;
  Vector26 g;
  ++evaluations_;
  const float cost = cost_.linearise(obs_, p, shape_, h, g).total;
  step(p, h, g, config_.lm_damping, false);
  return cost;
}

// Levenberg-Marquardt: a step is kept only if it lowers the cost, else the damping grows.
float Tracker::refine(Pose& p, int steps, bool rigid) {
  Matrix26 h, h_next;
  Vector26 g, g_next;
  ++evaluations_;
  float cost = cost_.linearise(obs_, p, shape_, h, g).total;
  float damping = config_.lm_damping;
  for (int k = 0; k < steps; ++k) {
    Pose q = p;
    if (!step(q, h, g, damping, rigid)) break;
    ++evaluations_;
    const float c = cost_.linearise(obs_, q, shape_, h_next, g_next).total;
    if (c < cost) {
      p = q;
      cost = c;
      h = h_next;
      g = g_next;
      damping = std::max(0.5f * damping, 0.1f * config_.lm_damping);
    } else {
      damping *= 4;
    }
  }
  return cost;
}

// From nothing (after Qian et al.'s initialisation, by testing rather than detecting):
// the palm where the mask is thickest; its normal the view ray or the points' least
// axis, each both ways (palm or back to the camera), turned in 22.5 degree steps about it;
// fingers open, curled or hooked. Each hypothesis gets a few rigid Gauss-Newton steps; the
// best few then try the whole-hand shapes and each finger's five shapes by cost and get
// full steps. They seed the swarm.
// A hand turned so that its fingers point away from the mask's fingers fits a flat
// silhouette almost as well (the data term cannot tell), so the search does not try it.
// Fingers pointing at the camera project too short to say.
bool Tracker::points_away_from_fingers(const Eigen::Vector3f& palm, const Eigen::Vector3f& finger) const {
  if (!obs_.has_finger_direction()) return false;
  const float z = palm.z();
  const Eigen::Vector2f image(camera_.fx * (finger.x() * z - palm.x() * finger.z()),
                              camera_.fy * (finger.y() * z - palm.y() * finger.z()));
  const float length = image.norm() / (camera_.fx * z);  // projected length of a unit direction
  return length > 0.3f && image.normalized().dot(obs_.finger_direction()) < 0;
}

// Each hand searched and its swarm run in turn (one for a fixed hand); the better fit is
// kept. Comparing the hands only after their swarms: a rigid fit of the wrong hand (a
// right palm for a left hand's back) often costs less than the right one's.
void Tracker::search_both_hands() {
  const Handedness last_side = shape_.side;
  const std::array<Handedness, 2> both = {Handedness::left, Handedness::right};
  Pose best{};
  float best_cost = 1e30f;
  HandShape best_shape = shape_;
  for (int k = 0; k < (fixed_side_ ? 1 : 2); ++k) {
    shape_ = user_;
    shape_.side = fixed_side_.value_or(both[k]);
    search(shape_.side == last_side);
    optimise();
    if (global_cost_ < best_cost) {
      best_cost = global_cost_;
      best = global_;
      best_shape = shape_;
    }
  }
  shape_ = best_shape;
  global_ = best;
  global_cost_ = best_cost;
}

// The hypotheses of shape_'s hand (and the last guess, where it was of this hand) seed
// the swarm.
void Tracker::search(bool with_previous) {
  int n = orientation_hypotheses();
  if (have_previous_ && with_previous) {  // the last frame's best guess competes too
    Pose p = previous_;
    hypothesis_cost_[n] = refine(p, config_.search_rigid_steps, false);
    hypotheses_[n++] = p;
  }
  const int keep = keep_distinct(n);
  try_hand_shapes(keep);
  try_finger_shapes(keep);
  if (config_.search_scales) search_scale(keep);
  // The swarm: an equal share around each kept hypothesis.
  const int particles = particle_count();
  for (int k = 0; k < keep; ++k) {
    const int first = k * particles / keep, last = (k + 1) * particles / keep;
    seed_around(hypotheses_[k], first, last - first, 1.0f);
  }
}

// The palm at the thickest point of the mask, its normal each of the four candidates,
// turned about it, the fingers in each search shape: each refitted rigidly. The number made.
int Tracker::orientation_hypotheses() {
  const Eigen::Vector3f ray = obs_.palm_surface().normalized();
  const Eigen::Vector3f palm = obs_.palm_surface() + kPalmDepth * shape_.scale * ray;
  const Eigen::Matrix3f axes = obs_.axes();
  const Eigen::Vector3f least = axes.col(2).dot(ray) > 0 ? Eigen::Vector3f(-axes.col(2)) : axes.col(2);
  const std::array<Eigen::Vector3f, 4> normals = {-ray, ray, least, -least};
  int n = 0;
  for (const Eigen::Vector3f& normal : normals) {
    Eigen::Vector3f up = axes.col(0) - axes.col(0).dot(normal) * normal;
    if (up.norm() < 1e-3f) up = axes.col(1) - axes.col(1).dot(normal) * normal;
    up.normalize();
    for (int turn = 0; turn < kSearchTurns; ++turn) {
      const Eigen::Vector3f u = Eigen::AngleAxisf(kTwoPi * static_cast<float>(turn) / kSearchTurns, normal) * up;
      if (points_away_from_fingers(palm, u)) continue;
      n = add_orientation(palm, u, normal, n);
    }
  }
  return n;
}

// The hypotheses of one orientation (fingers along `up`, palm facing along `normal`), one
// per search shape, each refitted rigidly; the count after them.
int Tracker::add_orientation(const Eigen::Vector3f& palm, const Eigen::Vector3f& up, const Eigen::Vector3f& normal,
                             int n) {
  Eigen::Matrix3f r;
  r.col(1) = up;
  r.col(2) = normal;
  r.col(0) = up.cross(normal);
  const std::array<float, 3> angles = rotation_angles(r);
  for (const int shape : kSearchShapes) {
    Pose p{};
    for (int d = 0; d < 3; ++d) {
      p[tx + d] = palm[d];
      p[rx + d] = angles[d];
    }
    for (int f = 0; f < kFingers; ++f) set_finger(p, f, shape);
    hypothesis_cost_[n] = refine(p, config_.search_rigid_steps, true);
    hypotheses_[n++] = p;
  }
  return n;
}

// Moves the best few of the n hypotheses that differ in orientation to the front (a wrong
// turn of the right shape often scores close to the best; near copies of one hypothesis
// would crowd the others out); how many. Partial selection sort: n is small.
int Tracker::keep_distinct(int n) {
  int keep = 0;
  for (int i = 0; i < n && keep < config_.search_keep; ++i) {
    int best = i;
    for (int j = i + 1; j < n; ++j)
      if (hypothesis_cost_[j] < hypothesis_cost_[best]) best = j;
    std::swap(hypotheses_[i], hypotheses_[best]);
    std::swap(hypothesis_cost_[i], hypothesis_cost_[best]);
    bool distinct = true;
    for (int k = 0; k < keep; ++k) distinct = distinct && turned_apart(hypotheses_[k], hypotheses_[i]);
    if (!distinct) continue;
    std::swap(hypotheses_[keep], hypotheses_[i]);
    std::swap(hypothesis_cost_[keep], hypothesis_cost_[i]);
    ++keep;
  }
  return keep;
}

// Each kept orientation tries the whole-hand shapes, refitted rigidly.
void Tracker::try_hand_shapes(int keep) {
  for (int i = 0; i < keep; ++i) {
    for (const auto& shape : kHandShape) {
      Pose q = hypotheses_[i];
      for (int f = 0; f < kFingers; ++f) set_finger(q, f, shape[f]);
      if (const float c = refine(q, config_.search_rigid_steps, true); c < hypothesis_cost_[i]) {
        hypothesis_cost_[i] = c;
        hypotheses_[i] = q;
      }
    }
  }
}

// Then each finger's shapes by cost, and full steps. Two rounds: the palm moves once the
// fingers fit, which can change their best shapes.
void Tracker::try_finger_shapes(int keep) {
  for (int round = 0; round < 2; ++round)
    for (int i = 0; i < keep; ++i) {
      Pose& p = hypotheses_[i];
      float cost = hypothesis_cost_[i];
      for (int f = 0; f < kFingers; ++f)
        for (int state = 0; state < kFingerStates; ++state) {
          Pose q = p;
          set_finger(q, f, state);
          if (const float c = evaluate(q); c < cost) {
            cost = c;
            p = q;
          }
        }
      hypothesis_cost_[i] = refine(p, config_.search_full_steps, false);
    }
}

// The hand's size: the best hypothesis refitted at a few sizes around the current one;
// a wrong size alone can cost more than a wrong finger. Within +-25 % of the user's size
// until close fits have taught it (adult hands differ by about that from the default),
// +-10 % after: searching frame after frame on stereo depth drifted the size step by
// step to 1.26 (B6Random).
void Tracker::search_scale(int keep) {
  int best = 0;
  for (int i = 1; i < keep; ++i)
    if (hypothesis_cost_[i] < hypothesis_cost_[best]) best = i;
  const float current = shape_.scale;
  float best_scale = current;
  const float reach = user_known_ ? 0.1f : 0.25f;
  const float low = std::max(0.5f, (1 - reach) * user_.scale), high = std::min(1.5f, (1 + reach) * user_.scale);
  for (const float f : {0.85f, 0.9f, 0.95f, 1.05f, 1.1f, 1.15f}) {
    shape_.scale = std::clamp(current * f, low, high);
    if (shape_.scale == current) continue;
    Pose p = hypotheses_[best];
    if (const float c = refine(p, 2, false); c < hypothesis_cost_[best]) {
      hypothesis_cost_[best] = c;
      hypotheses_[best] = p;
      best_scale = shape_.scale;
    }
  }
  shape_.scale = best_scale;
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
      for (int k = 0; k < steps; ++k) {
        const Pose before = x_[i];
        note(i, before, gauss_newton(x_[i]));
      }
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
    optimise();
  } else {
    search_both_hands();
  }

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
  // The shape learns from close fits only, after the frame's result (that one is the
  // fitted shape's).
  if (tracking && config_.calibrate && rms <= config_.found_rms_mm && !jumped) {
    calibrator_.update(cost_, obs_, global_, shape_);
    user_.scale = shape_.scale;
    user_.proportions = shape_.proportions;
    user_known_ = user_known_ || calibrator_.frames() >= kFramesToKnowTheUser;
  }
  // About 1 at a perfect fit, 0.5 at half the loss threshold.
  const float x = rms / (0.5f * config_.lost_rms_mm);
  result_.confidence = std::exp(-0.6931472f * x * x);
  return result_;
}

void Tracker::finish(const Pose& pose, float cost, TrackState state) {
  result_.pose = pose;
  result_.shape = shape_;
  result_.joints = pose_joints(pose, shape_);
  result_.cost = cost;
  result_.state = state;
  result_.cost_evaluations = evaluations_;
  for (int j = 0; j < kJoints; ++j)
    for (int c = 0; c < 3; ++c)
      result_.smoothed[j][c] = config_.smoothing ? filters_[3 * j + c](result_.joints[j][c]) : result_.joints[j][c];
}

void Tracker::start_from(const Pose& pose, float scale, std::optional<Handedness> side) {
  require(scale >= 0.5f && scale <= 1.5f, "start scale must lie in 0.5 .. 1.5", scale);
  shape_.scale = scale;
  if (side && !fixed_side_) shape_.side = *side;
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
  shape_.scale = user_.scale;
  shape_.proportions = user_.proportions;
  for (OneEuroFilter& f : filters_) f.reset();
}

void Tracker::set_user_shape(const HandShape& shape) {
  require(shape.scale >= 0.5f && shape.scale <= 1.5f, "the user's hand size must lie in 0.5 .. 1.5", shape.scale);
  user_.scale = shape_.scale = shape.scale;
  user_.proportions = shape_.proportions = clamp_proportions(shape.proportions);
  user_known_ = true;
}

namespace {

using Matrix27 = Eigen::Matrix<float, 27, 27>;
using Vector27 = Eigen::Matrix<float, 27, 1>;

// The palm centre and the five finger bases are rigid: a similarity transform (Umeyama's
// least squares) from the model's to the given ones gives position, rotation and size.
Pose similarity_start(const HandJoints& joints, Handedness side, float* size) {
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
  *size = svd.singularValues().dot(sign) / src_var;
  const std::array<float, 3> angles = rotation_angles(r);
  Pose p{};
  for (int d = 0; d < 3; ++d) {
    p[tx + d] = joints[0][d];
    p[rx + d] = angles[d];
  }
  // The finger angles start half-way into their range so that no finger starts at a
  // limit where the gradient of a bent finger can vanish.
  for (int d = first_finger_dof; d < kDofs; ++d) p[d] = std::clamp(0.3f, pose_lower()[d], pose_upper()[d]);
  return p;
}

// The sum of squared distances between the pose's joints and the given ones.
float joint_misfit(const HandJoints& joints, const Pose& pose, float size, Handedness side) {
  const HandJoints j = pose_joints(pose, {size, side});
  float e = 0;
  for (int k = 0; k < kJoints; ++k)
    for (int c = 0; c < 3; ++c) e += (j[k][c] - joints[k][c]) * (j[k][c] - joints[k][c]);
  return e;
}

// The Gauss-Newton normal equations of the joint residuals over the 26 DOFs and the size.
void joint_normals(const HandJoints& joints, const Pose& p, float s, Handedness side, Matrix27& h, Vector27& g) {
  JointJacobians jac;
  const HandJoints j = pose_joints(p, {s, side}, &jac);
  h = Matrix27::Zero();
  g = Vector27::Zero();
  for (int k = 0; k < kJoints; ++k) {
    const PointDofs d = point_dofs(joint_finger(k), joint_bone(k));
    Eigen::Matrix<float, 3, 27> row = Eigen::Matrix<float, 3, 27>::Zero();
    for (int c = 0; c < d.count; ++c) row.col(d.dof[c]) = jac.d[k].col(c);
    row.col(26) = jac.d_scale[k];
    const Eigen::Vector3f e(j[k][0] - joints[k][0], j[k][1] - joints[k][1], j[k][2] - joints[k][2]);
    // Lazy (coefficient-based) products: Eigen's blocked product for 27 x 27 triggers a false
    // -Wmaybe-uninitialized in GCC 12.2's AVX-512 headers (their self-initialised __Y).
    h.noalias() += row.transpose().lazyProduct(row);
    g.noalias() += row.transpose().lazyProduct(e);
  }
}

}  // namespace

// The similarity transform's start, then Levenberg-Marquardt on all 27.
Pose fit_to_joints(const HandJoints& joints, float* scale, Handedness side) {
  float s;
  Pose p = similarity_start(joints, side, &s);
  float error = joint_misfit(joints, p, s, side), lambda = 1e-2f;
  for (int it = 0; it < 100 && error > 1e-6f; ++it) {
    Matrix27 h;
    Vector27 g;
    joint_normals(joints, p, s, side, h, g);
    Matrix27 a = h;
    for (int d = 0; d < 27; ++d) a(d, d) += lambda * h(d, d) + 1e-6f;
    const Vector27 step = -a.ldlt().solve(g);
    Pose q = p;
    for (int d = 0; d < kDofs; ++d) q[d] += step[d];
    q = clamp_to_limits(q);
    const float qs = std::clamp(s + step[26], 0.5f, 1.5f);
    const float qe = joint_misfit(joints, q, qs, side);
    if (qe < error) {
      p = q;
      s = qs;
      error = qe;
      lambda = std::max(lambda * 0.3f, 1e-6f);
    } else {
      lambda *= 10;
      if (lambda > 1e6f) break;
    }
  }
  if (scale) *scale = s;
  return p;
}

void Tracker::account(BufferList& buffers) const {
  obs_.account(buffers);
  buffers.add("point costs", cost_.point_bytes());
}

}  // namespace sh::track

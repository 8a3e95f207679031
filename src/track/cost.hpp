#pragma once
#include <Eigen/Core>
#include <array>
#include <vector>

#include "track/hand_model.hpp"
#include "track/observation.hpp"

namespace sh::track {

// Qian et al.'s energy, every term a mean of squared millimetres so that one mm of
// misfit costs about the same whichever term sees it; equal weights are therefore the
// default. The depth margin covers sensor noise (1-2 mm at arm's length) plus the gap
// between our spheres and a hand's real surface (a few mm between spheres).
struct CostWeights {
  float data = 1.0f;        // points to the nearest sphere surface
  float silhouette = 1.0f;  // sphere centres projecting off the mask (its distance, mm)
  float depth = 1.0f;       // spheres in front of the observed surface
  float collision = 1.0f;   // overlap of spheres on different fingers
  // Spheres may lie this far in front of the observed depth. Stereo depth on a hand is
  // off by 2-3 px on average and more at the silhouette (6.5 mm per pixel at 800 mm); a
  // tight margin there pushes the fit behind the truth, a loose one lets it drift where
  // the stereo is good. Synthetic Random sequences (PCK AUC) / the real STB frame's
  // perturbed starts (of 20 within 15 mm), before the heel sphere: 10 mm 0.938 / 19,
  // 25 mm 0.948 / 17, 40 mm 0.968 / 14. TrackerConfig::for_active_depth() takes 10 mm.
  float depth_margin_mm = 25.0f;
  // Data residuals are capped here: stereo depth has outliers and its mask can hold the
  // wrist or bits of background, points no sphere should chase (STB frame 0; on the
  // synthetic stereo the search from scratch found B6Random 0.75 -> 0.89 PCK AUC).
  // TrackerConfig::for_active_depth() turns it off: on clean depth the cap narrows the
  // search's basin (capped points pull on nothing).
  float data_cap_mm = 15.0f;
};

struct CostTerms {
  float data = 0, silhouette = 0, depth = 0, collision = 0, total = 0;
};

using Matrix26 = Eigen::Matrix<float, kDofs, kDofs>;
using Vector26 = Eigen::Matrix<float, kDofs, 1>;

// Per sphere, the Gauss-Newton terms of the data, silhouette and depth residuals with
// respect to its centre: sum w de/dc de/dc^T and sum w e de/dc. Any parameters that move
// the centres (pose, hand shape) get theirs as J^T h J and J^T g.
struct CentreNormals {
  std::array<Eigen::Matrix3f, kSpheres> h;
  std::array<Eigen::Vector3f, kSpheres> g;
};

// Evaluates the energy of poses against one observation; scratch sized at construction.
class Cost {
 public:
  explicit Cost(int max_points, const CostWeights& weights = {});
  const CostWeights& weights() const { return weights_; }
  std::size_t point_bytes() const { return (distance_.capacity() + nearest_.capacity()) * 4; }
  // The pose is clamped to the joint limits first.
  CostTerms evaluate(const Observation& obs, const Pose& pose, const HandShape& shape);
  // Also the Gauss-Newton normal equations of the same (weighted) residuals r:
  // h = J^T J, g = J^T r, so that the step is -(h + damping)^-1 g.
  CostTerms linearise(const Observation& obs, const Pose& pose, const HandShape& shape, Matrix26& h, Vector26& g);
  // The same terms (but collision) per sphere centre, for spheres already posed.
  CostTerms linearise_centres(const Observation& obs, const SphereSet& spheres, CentreNormals& normals);
  // Pairs of spheres checked for collision: on different fingers, apart in the rest pose.
  int collision_pairs() const { return pair_count_; }

 private:
  CostTerms terms(const Observation& obs, const SphereSet& s, const SphereJacobians* jac, Matrix26* h, Vector26* g);
  void nearest_spheres(const Observation& obs, const SphereSet& s);

  CostWeights weights_;
  int max_points_;
  std::vector<float> distance_;  // per point: |dist to centre - radius| of its nearest sphere
  std::vector<int> nearest_;
  static constexpr int kFingerSpheres = kSpheres - kPalmSpheres;
  static constexpr int kMaxPairs = kFingerSpheres * (kFingerSpheres - 1) / 2;
  std::array<std::array<std::int8_t, 2>, kMaxPairs> pairs_;
  int pair_count_ = 0;
};

}  // namespace sh::track

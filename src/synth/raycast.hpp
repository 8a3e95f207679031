#pragma once
#include <Eigen/Core>
#include <cmath>

#include "synth/hand.hpp"

namespace sh::synth {

// Ray o + s v (v need not be unit length). Each test returns the nearest s > 0 at which the
// ray enters the shape, or +inf, and the outward normal there.
constexpr float kMiss = INFINITY;

inline float hit_sphere(const Eigen::Vector3f& o, const Eigen::Vector3f& v, const Eigen::Vector3f& c, float r) {
  const Eigen::Vector3f w = o - c;
  const float a = v.squaredNorm(), b = w.dot(v), k = w.squaredNorm() - r * r;
  const float disc = b * b - a * k;
  if (disc < 0) return kMiss;
  const float s = (-b - std::sqrt(disc)) / a;
  return s > 0 ? s : kMiss;
}

// The convex hull of two spheres: their caps and the cone tangent to both. Every entry
// point of a sphere lies at or behind the hull's, so the nearest of the three is the hull's.
inline float hit_capsule(const Eigen::Vector3f& o, const Eigen::Vector3f& v, const Capsule& c,
                         Eigen::Vector3f* normal) {
  float best = hit_sphere(o, v, c.a, c.ra);
  bool on_a = true;
  const float sb = hit_sphere(o, v, c.b, c.rb);
  if (sb < best) {
    best = sb;
    on_a = false;
  }
  const Eigen::Vector3f axis = c.b - c.a;
  const float length = axis.norm();
  bool on_band = false;
  Eigen::Vector3f band_normal = Eigen::Vector3f::Zero();
  if (length > std::abs(c.ra - c.rb) + 1e-3f) {
    const Eigen::Vector3f u = axis / length;
    const float sin_t = (c.ra - c.rb) / length, cos2 = 1 - sin_t * sin_t, cos_t = std::sqrt(cos2);
    const Eigen::Vector3f w = o - c.a;
    const float t0 = w.dot(u), tv = v.dot(u);
    const float qa = cos2 * v.squaredNorm() - tv * tv;
    const float qb = cos2 * w.dot(v) - t0 * tv + c.ra * sin_t * tv;  // half the linear term
    const float qc = cos2 * w.squaredNorm() - t0 * t0 - c.ra * c.ra + 2 * c.ra * sin_t * t0;
    const float disc = qb * qb - qa * qc;
    if (std::abs(qa) > 1e-9f && disc >= 0) {
      const float root = std::sqrt(disc);
      for (float s : {(-qb - root) / qa, (-qb + root) / qa}) {
        if (!(s > 0) || s >= best) continue;
        const float t = t0 + s * tv;
        const float rho = (c.ra - t * sin_t) / cos_t;
        const float along = t * cos_t - rho * sin_t;
        if (rho < 0 || along < 0 || along > length * cos_t) continue;
        const Eigen::Vector3f radial = (w + s * v - t * u) / std::max(rho, 1e-6f);
        best = s;
        on_band = true;
        band_normal = (sin_t * u + cos_t * radial).normalized();
      }
    }
  }
  if (best != kMiss && normal) {
    if (on_band)
      *normal = band_normal;
    else
      *normal = (o + best * v - (on_a ? c.a : c.b)).normalized();
  }
  return best;
}

// Ellipsoid as the unit sphere under to_unit (= diag(1 / half axes) * R^T) about centre.
struct Ellipsoid {
  Eigen::Vector3f centre;
  Eigen::Matrix3f to_unit;
};

inline float hit_ellipsoid(const Eigen::Vector3f& o, const Eigen::Vector3f& v, const Ellipsoid& e,
                           Eigen::Vector3f* normal) {
  const Eigen::Vector3f ou = e.to_unit * (o - e.centre), vu = e.to_unit * v;
  const float s = hit_sphere(ou, vu, Eigen::Vector3f::Zero(), 1.0f);
  if (s != kMiss && normal) *normal = (e.to_unit.transpose() * (ou + s * vu)).normalized();
  return s;
}

}  // namespace sh::synth

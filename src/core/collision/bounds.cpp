// Capsule bounds of shapes (see bounds.hpp).
#include "collision/bounds.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "collision/checker.hpp"

namespace cukekin::col {

namespace {

// A capsule about `vertices` along `axis` (unit): the line through the centre of their
// projections' box on the normal plane, the radius their farthest distance from it, the
// segment as short as that radius allows. A capsule is convex, so holding the vertices it
// holds the triangles between them.
Bound capsule_about(const std::vector<Vec3s>& vertices, const Vec3s& axis) {
  const Vec3s u = axis.unitOrthogonal(), w = axis.cross(u);
  double lo_u = std::numeric_limits<double>::infinity(), hi_u = -lo_u, lo_w = lo_u, hi_w = -lo_u;
  for (const Vec3s& v : vertices) {
    lo_u = std::min(lo_u, u.dot(v));
    hi_u = std::max(hi_u, u.dot(v));
    lo_w = std::min(lo_w, w.dot(v));
    hi_w = std::max(hi_w, w.dot(v));
  }
  const Vec3s base = 0.5 * (lo_u + hi_u) * u + 0.5 * (lo_w + hi_w) * w;
  double radius = 0;
  for (const Vec3s& v : vertices) radius = std::max(radius, (v - base - axis.dot(v) * axis).norm());
  // Vertex v (height t, distance p from the line) lies in the capsule of segment [s0, s1]
  // when s0 - h <= t <= s1 + h, h = sqrt(radius^2 - p^2).
  double s0 = std::numeric_limits<double>::infinity(), s1 = -s0;
  for (const Vec3s& v : vertices) {
    const double t = axis.dot(v), p = (v - base - t * axis).norm();
    const double h = std::sqrt(std::max(0.0, radius * radius - p * p));
    s0 = std::min(s0, t + h);
    s1 = std::max(s1, t - h);
  }
  if (s0 > s1) s0 = s1 = 0.5 * (s0 + s1);  // one ball holds them all
  Bound b;
  b.axis = axis;
  b.center = base + 0.5 * (s0 + s1) * axis;
  b.outer_half = 0.5 * (s1 - s0);
  b.outer_radius = radius * (1 + 1e-12) + 1e-12;  // rounding: never a vertex outside
  return b;
}

// The capsule of least volume about a mesh's vertices along its principal axis or a
// coordinate axis.
Bound mesh_bound(const std::vector<Vec3s>& vertices) {
  Vec3s mean = Vec3s::Zero();
  for (const Vec3s& v : vertices) mean += v;
  mean /= static_cast<double>(vertices.size());
  coal::Matrix3s covariance = coal::Matrix3s::Zero();
  for (const Vec3s& v : vertices) covariance += (v - mean) * (v - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<coal::Matrix3s> eigen(covariance);
  const Vec3s axes[4] = {eigen.eigenvectors().col(2).normalized(), Vec3s::UnitX(), Vec3s::UnitY(),
                         Vec3s::UnitZ()};
  Bound best;
  double best_volume = std::numeric_limits<double>::infinity();
  for (const Vec3s& axis : axes) {
    if (!axis.allFinite()) continue;
    const Bound b = capsule_about(vertices, axis);
    const double r = b.outer_radius;
    const double volume = r * r * (2 * b.outer_half + 4.0 / 3.0 * r);
    if (volume < best_volume) {
      best_volume = volume;
      best = b;
    }
  }
  return best;
}

}  // namespace

Bound bound_of(std::int32_t kind, const double* p, const std::vector<Vec3s>* vertices) {
  Bound b;
  switch (kind) {
    case SHAPE_SPHERE:
      b.outer_radius = b.inner_radius = p[0];
      break;
    case SHAPE_CAPSULE:
      b.outer_half = b.inner_half = 0.5 * p[1];
      b.outer_radius = b.inner_radius = p[0];
      break;
    case SHAPE_CYLINDER:  // radius p[0], length p[1] along z
      b.outer_half = 0.5 * p[1];
      b.outer_radius = p[0];
      b.inner_radius = std::min(p[0], 0.5 * p[1]);
      b.inner_half = 0.5 * p[1] - b.inner_radius;
      break;
    case SHAPE_BOX: {  // along its longest side
      int k = 0;
      for (int i = 1; i < 3; ++i)
        if (p[i] > p[k]) k = i;
      const double s1 = p[(k + 1) % 3], s2 = p[(k + 2) % 3];
      b.axis = Vec3s::Unit(k);
      b.outer_half = 0.5 * p[k];
      b.outer_radius = 0.5 * std::hypot(s1, s2);
      b.inner_radius = 0.5 * std::min(s1, s2);
      b.inner_half = 0.5 * p[k] - b.inner_radius;
      break;
    }
    default:  // a mesh: the smallest of a few capsules about its vertices, no inner one
      b = mesh_bound(*vertices);
      break;
  }
  return b;
}

}  // namespace cukekin::col

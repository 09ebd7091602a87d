// Building coal's shapes from the checker's arrays (see shapes.hpp).
#include "collision/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <exception>
#include <stdexcept>
#include <utility>
#include <vector>

#include <coal/BVH/BVH_model.h>
#include <coal/shape/convex.h>
#include <coal/shape/geometric_shapes.h>

namespace cukekin::col {

using coal::Transform3s;
using coal::Vec3s;

std::shared_ptr<coal::CollisionGeometry> make_shape(std::int32_t kind, const double* p) {
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(p[k])) throw std::invalid_argument("shape parameters must be finite");
  switch (kind) {
    case SHAPE_SPHERE:
      if (!(p[0] > 0)) break;
      return std::make_shared<coal::Sphere>(p[0]);
    case SHAPE_BOX:
      if (!(p[0] > 0 && p[1] > 0 && p[2] > 0)) break;
      return std::make_shared<coal::Box>(p[0], p[1], p[2]);
    case SHAPE_CAPSULE:
      if (!(p[0] > 0 && p[1] >= 0)) break;
      return std::make_shared<coal::Capsule>(p[0], p[1]);
    case SHAPE_CYLINDER:
      if (!(p[0] > 0 && p[1] > 0)) break;
      return std::make_shared<coal::Cylinder>(p[0], p[1]);
    default:
      throw std::invalid_argument("unknown shape kind");
  }
  throw std::invalid_argument("shape sizes must be > 0");
}

// See shapes.hpp.
std::shared_ptr<coal::CollisionGeometry> make_mesh(const Shapes& shapes, const double* p,
                                                   std::size_t& vertex, std::size_t& triangle) {
  if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && p[0] >= 3 && p[1] >= 1))
    throw std::invalid_argument("a mesh needs 3 vertices and 1 triangle or more");
  const auto nv = static_cast<std::size_t>(p[0]);
  const auto nt = static_cast<std::size_t>(p[1]);
  if (vertex + nv > shapes.vertex_count || triangle + nt > shapes.triangle_count)
    throw std::invalid_argument("mesh sizes exceed the vertices and triangles given");
  std::vector<Vec3s> points(nv);
  for (std::size_t k = 0; k < nv; ++k) {
    const double* v = shapes.vertices + 3 * (vertex + k);
    if (!(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2])))
      throw std::invalid_argument("mesh vertices must be finite");
    points[k] = Vec3s(v[0], v[1], v[2]);
  }
  for (std::size_t k = 0; k < 3 * nt; ++k) {
    const std::int32_t t = shapes.triangles[3 * triangle + k];
    if (t < 0 || static_cast<std::size_t>(t) >= nv)
      throw std::invalid_argument("mesh triangle index out of range");
  }
  const std::vector<std::int32_t> kept =
      kept_triangles(shapes.vertices + 3 * vertex, shapes.triangles + 3 * triangle, nt);
  std::vector<coal::Triangle> faces(kept.size() / 3);
  for (std::size_t k = 0; k < faces.size(); ++k)
    faces[k].set(static_cast<coal::Triangle::index_type>(kept[3 * k]),
                 static_cast<coal::Triangle::index_type>(kept[3 * k + 1]),
                 static_cast<coal::Triangle::index_type>(kept[3 * k + 2]));
  vertex += nv;
  triangle += nt;
  auto mesh = std::make_shared<coal::BVHModel<coal::OBBRSS>>();
  if (mesh->beginModel(static_cast<unsigned int>(faces.size()), static_cast<unsigned int>(nv)) !=
          coal::BVH_OK ||
      mesh->addSubModel(points, faces) != coal::BVH_OK || mesh->endModel() != coal::BVH_OK)
    throw std::invalid_argument("coal could not build the mesh's bounding volumes");
  return mesh;
}

// The relative area under which a triangle is a segment but for rounding (64 ulps of 1).
constexpr double kFlatTriangle = 64 * std::numeric_limits<double>::epsilon();

std::vector<std::int32_t> kept_triangles(const double* vertices, const std::int32_t* triangles,
                                         std::size_t nt) {
  const auto at = [&](std::int32_t i) {
    const double* v = vertices + 3 * static_cast<std::size_t>(i);
    return Vec3s(v[0], v[1], v[2]);
  };
  std::vector<std::int32_t> kept;
  kept.reserve(3 * nt);
  for (std::size_t k = 0; k < nt; ++k) {
    const std::int32_t* t = triangles + 3 * k;
    const Vec3s a = at(t[0]), b = at(t[1]), c = at(t[2]);
    // Eigen's normalize() leaves a normal of squared norm 0 (underflow included) at 0.
    if (!((b - a).cross(c - a).squaredNorm() > 0 && (c - b).cross(a - b).squaredNorm() > 0 &&
          (a - c).cross(b - c).squaredNorm() > 0))
      continue;
    // Collinear but for rounding (a segment's three points, scaled non-uniformly: a cross
    // product of 1e-18 m^2): its normal is the rounding's, and coal calls a sphere 0.06 to
    // 0.4 m away colliding with it, as with a zero-area one. Twice the area within
    // kFlatTriangle of its longest side squared: left out as those.
    const double longest = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(),
                                     (a - c).squaredNorm()});
    if (!((b - a).cross(c - a).norm() > kFlatTriangle * longest)) continue;
    kept.insert(kept.end(), t, t + 3);
  }
  if (kept.empty()) throw std::invalid_argument("a mesh needs a triangle of positive area");
  return kept;
}

namespace {

// Whether points lie within 1e-6 of their extent of a plane (or a line, or a point): qhull
// reports such an input's flat first simplex (QH6154) through an error stream coal leaves
// unset, and the process dies (a planar mesh of 4 vertices on a link: a segfault).
bool flat_points(const Vec3s* p, std::size_t n) {
  if (n < 4) return true;
  Vec3s lo = p[0], hi = p[0];
  for (std::size_t i = 1; i < n; ++i) {
    lo = lo.cwiseMin(p[i]);
    hi = hi.cwiseMax(p[i]);
  }
  const double tolerance = 1e-6 * (hi - lo).norm();
  if (!(tolerance > 0)) return true;
  const auto farthest = [&](const auto& measure) {
    std::size_t best = 0;
    double most = -1;
    for (std::size_t i = 0; i < n; ++i) {
      const double m = measure(p[i]);
      if (m > most) {
        most = m;
        best = i;
      }
    }
    return std::pair{best, most};
  };
  const Vec3s a = p[farthest([&](const Vec3s& x) { return (x - p[0]).squaredNorm(); }).first];
  const auto [ib, side] = farthest([&](const Vec3s& x) { return (x - a).norm(); });
  if (!(side > tolerance)) return true;
  const Vec3s axis = (p[ib] - a) / side;
  const auto [ic, off] = farthest([&](const Vec3s& x) { return (x - a).cross(axis).norm(); });
  if (!(off > tolerance)) return true;
  const Vec3s normal = axis.cross(p[ic] - a).normalized();
  double below = 0, above = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double h = (p[i] - a).dot(normal);
    below = std::min(below, h);
    above = std::max(above, h);
  }
  return !(above - below > tolerance);
}

}  // namespace

// The convex hull of a mesh's vertices (qhull, through coal), or nullptr when qhull fails
// or is not asked (a flat mesh): that mesh then goes to coal's mesh test directly.
std::shared_ptr<coal::CollisionGeometry> hull_of(coal::CollisionGeometry& shape) {
  auto& mesh = static_cast<coal::BVHModel<coal::OBBRSS>&>(shape);
  if (!mesh.vertices || flat_points(mesh.vertices->data(), mesh.num_vertices)) return nullptr;
  try {
    mesh.buildConvexHull(true, "Qt");  // the facets kept: deep_hull_of's planes
  } catch (const std::exception&) {
    return nullptr;
  }
  if (!mesh.convex || mesh.convex->num_points < 4) return nullptr;
  std::shared_ptr<coal::CollisionGeometry> hull = mesh.convex;
  hull->computeLocalAABB();
  return hull;
}

namespace {

// The vertices of the largest part of the mesh that triangles sharing vertex indices join
// (kDeepProbes of them at most, evenly through the part).
std::vector<Vec3s> largest_part(const double* vertices, std::size_t nv,
                                const std::int32_t* triangles, std::size_t nt) {
  std::vector<std::size_t> root(nv);
  std::iota(root.begin(), root.end(), 0);
  const auto find = [&](std::size_t k) {
    while (root[k] != k) k = root[k] = root[root[k]];
    return k;
  };
  std::vector<char> used(nv, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    const std::int32_t* f = triangles + 3 * t;
    for (int i = 0; i < 3; ++i) used[static_cast<std::size_t>(f[i])] = 1;
    for (int i = 1; i < 3; ++i)
      root[find(static_cast<std::size_t>(f[i]))] = find(static_cast<std::size_t>(f[0]));
  }
  std::vector<std::size_t> size(nv, 0);
  for (std::size_t k = 0; k < nv; ++k)
    if (used[k]) ++size[find(k)];
  const std::size_t big =
      static_cast<std::size_t>(std::max_element(size.begin(), size.end()) - size.begin());
  std::vector<std::size_t> part;
  for (std::size_t k = 0; k < nv; ++k)
    if (used[k] && find(k) == big) part.push_back(k);
  std::vector<Vec3s> out;
  const std::size_t step = std::max<std::size_t>(1, (part.size() + kDeepProbes - 1) / kDeepProbes);
  for (std::size_t i = 0; i < part.size(); i += step) {
    const std::size_t k = part[i];
    out.emplace_back(vertices[3 * k], vertices[3 * k + 1], vertices[3 * k + 2]);
  }
  return out;
}

}  // namespace

// See shapes.hpp.
DeepHull deep_hull_of(const coal::CollisionGeometry* hull, const double* vertices,
                      std::size_t nv, const std::int32_t* triangles, std::size_t nt,
                      const std::vector<Ball>& inner) {
  DeepHull out;
  out.probes = largest_part(vertices, nv, triangles, nt);
  const auto* convex = dynamic_cast<const coal::Convex<coal::Triangle>*>(hull);
  if (convex == nullptr || inner.empty() || !convex->polygons || !convex->points ||
      convex->num_polygons > kDeepPlanes)
    return out;
  const std::vector<Vec3s>& corners = *convex->points;
  const auto vertex = [&](std::size_t k) {
    return Vec3s(vertices[3 * k], vertices[3 * k + 1], vertices[3 * k + 2]);
  };
  std::vector<Vec3s> normals;
  std::vector<double> offsets;
  double scale = 0;  // the largest coordinate [m]: the rounding's scale
  for (std::size_t k = 0; k < nv; ++k) scale = std::max(scale, vertex(k).cwiseAbs().maxCoeff());
  for (unsigned int f = 0; f < convex->num_polygons; ++f) {
    const coal::Triangle& t = (*convex->polygons)[f];
    const Vec3s a = corners[t[0]], b = corners[t[1]], c = corners[t[2]];
    Vec3s n = (b - a).cross(c - a);
    if (!(n.norm() > 0)) continue;
    n.normalize();
    double o = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < nv; ++k)  // every vertex on the inner side, whatever qhull said
      o = std::max(o, n.dot(vertex(k)));
    normals.push_back(n);
    offsets.push_back(o);
  }
  if (normals.size() < 4) return out;
  double depth = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    const std::int32_t* f = triangles + 3 * t;
    const Vec3s a = vertex(static_cast<std::size_t>(f[0])), b = vertex(static_cast<std::size_t>(f[1])),
                c = vertex(static_cast<std::size_t>(f[2]));
    double bound = std::numeric_limits<double>::infinity();
    for (std::size_t p = 0; p < normals.size() && bound > depth; ++p) {
      const Vec3s& n = normals[p];
      bound = std::min(bound, offsets[p] - std::min({n.dot(a), n.dot(b), n.dot(c)}));
    }
    depth = std::max(depth, bound);
  }
  // Rounded up past the rounding of the dot products (~1e-16 of the coordinates), then
  // kWitnessDepth deeper, as the other proofs of a collision ask.
  depth += 1e-12 * (1 + scale) + 1e-12;
  for (double& o : offsets) o -= depth + kWitnessDepth;
  const auto in_d = [&](const Vec3s& x) {
    for (std::size_t p = 0; p < normals.size(); ++p)
      if (!(normals[p].dot(x) < offsets[p])) return false;
    return true;
  };
  if (!std::any_of(inner.begin(), inner.end(), [&](const Ball& b) { return in_d(b.center); }))
    return out;
  out.normals = std::move(normals);
  out.offsets = std::move(offsets);
  out.depth = depth;
  return out;
}

std::size_t primitive_points(std::int32_t kind, const double* p, Vec3s* out) {
  std::size_t n = 0;
  switch (kind) {
    case SHAPE_SPHERE:
      out[n++] = Vec3s::Zero();
      for (int k = 0; k < 3; ++k)
        for (const double s : {-p[0], p[0]}) out[n++] = s * Vec3s::Unit(k);
      break;
    case SHAPE_BOX:
      out[n++] = Vec3s::Zero();
      for (int k = 0; k < 8; ++k)
        out[n++] = 0.5 * Vec3s((k & 1) ? p[0] : -p[0], (k & 2) ? p[1] : -p[1],
                               (k & 4) ? p[2] : -p[2]);
      break;
    case SHAPE_CAPSULE:
    case SHAPE_CYLINDER:  // the axis, end to end (a capsule's: its caps' tips too)
      for (int k = 0; k <= 8; ++k) out[n++] = Vec3s(0, 0, p[1] * (k / 8.0 - 0.5));
      if (kind == SHAPE_CAPSULE)
        for (const double s : {-1.0, 1.0}) out[n++] = Vec3s(0, 0, s * (0.5 * p[1] + p[0]));
      break;
    default:
      break;
  }
  return n;
}

Transform3s placement(const double* m) {
  coal::Matrix3s r;
  r << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return Transform3s(r, Vec3s(m[9], m[10], m[11]));
}

}  // namespace cukekin::col

// Building coal's shapes from the checker's arrays (see shapes.hpp).
#include "collision/shapes.hpp"

#include <cmath>
#include <exception>
#include <stdexcept>
#include <vector>

#include <coal/BVH/BVH_model.h>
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
  std::vector<coal::Triangle> faces(nt);
  for (std::size_t k = 0; k < nt; ++k) {
    const std::int32_t* t = shapes.triangles + 3 * (triangle + k);
    for (int i = 0; i < 3; ++i)
      if (t[i] < 0 || static_cast<std::size_t>(t[i]) >= nv)
        throw std::invalid_argument("mesh triangle index out of range");
    faces[k].set(static_cast<coal::Triangle::index_type>(t[0]),
                 static_cast<coal::Triangle::index_type>(t[1]),
                 static_cast<coal::Triangle::index_type>(t[2]));
  }
  vertex += nv;
  triangle += nt;
  auto mesh = std::make_shared<coal::BVHModel<coal::OBBRSS>>();
  if (mesh->beginModel(static_cast<unsigned int>(nt), static_cast<unsigned int>(nv)) !=
          coal::BVH_OK ||
      mesh->addSubModel(points, faces) != coal::BVH_OK || mesh->endModel() != coal::BVH_OK)
    throw std::invalid_argument("coal could not build the mesh's bounding volumes");
  return mesh;
}


// The convex hull of a mesh's vertices (qhull, through coal), or nullptr when qhull fails
// (a flat mesh): that mesh then goes to coal's mesh test directly.
std::shared_ptr<coal::CollisionGeometry> hull_of(coal::CollisionGeometry& shape) {
  auto& mesh = static_cast<coal::BVHModel<coal::OBBRSS>&>(shape);
  try {
    mesh.buildConvexHull(false, "Qt");
  } catch (const std::exception&) {
    return nullptr;
  }
  if (!mesh.convex || mesh.convex->num_points < 4) return nullptr;
  std::shared_ptr<coal::CollisionGeometry> hull = mesh.convex;
  hull->computeLocalAABB();
  return hull;
}

Transform3s placement(const double* m) {
  coal::Matrix3s r;
  r << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return Transform3s(r, Vec3s(m[9], m[10], m[11]));
}

}  // namespace cukekin::col

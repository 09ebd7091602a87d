// Building coal's shapes from the checker's arrays (Shapes, checker.hpp): primitives,
// meshes as coal's BVH of oriented boxes, a mesh's convex hull, a row's placement.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include <coal/collision_object.h>
#include <coal/math/transform.h>

#include "collision/checker.hpp"

namespace cukekin::col {

// A primitive of kind `kind` and parameters p[0..2]; throws std::invalid_argument for
// non-finite or non-positive sizes and unknown kinds.
std::shared_ptr<coal::CollisionGeometry> make_shape(std::int32_t kind, const double* p);

// A mesh as coal's BVH of oriented boxes (what pinocchio.buildGeomFromUrdf loads a URDF's
// mesh into), from the next vertices and triangles of `shapes`; `vertex`, `triangle`: where
// they start, advanced past them. Throws std::invalid_argument for a bad mesh.
std::shared_ptr<coal::CollisionGeometry> make_mesh(const Shapes& shapes, const double* p,
                                                   std::size_t& vertex, std::size_t& triangle);

// [m] added to the margin of the tests on hulls: GJK's answers are good to ~1e-6 m, and a
// hull test must never call a pair apart that coal's test of the meshes would not.
inline constexpr double kHullSlack = 1e-5;

// The convex hull of a mesh's vertices (qhull, through coal), or nullptr when qhull fails
// (a flat mesh): that mesh then goes to coal's mesh test directly.
std::shared_ptr<coal::CollisionGeometry> hull_of(coal::CollisionGeometry& shape);

// A row of 12 (rotation row-major, then translation) as a coal transform.
coal::Transform3s placement(const double* m);

}  // namespace cukekin::col

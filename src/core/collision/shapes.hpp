// Building coal's shapes from the checker's arrays (Shapes, checker.hpp): primitives,
// meshes as coal's BVH of oriented boxes, a mesh's convex hull, a row's placement.
#pragma once

#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <memory>
#include <vector>

#include <coal/collision.h>
#include <coal/distance.h>
#include <coal/collision_data.h>
#include <coal/collision_object.h>
#include <coal/math/transform.h>

#include "collision/checker.hpp"
#include "collision/spheres.hpp"

namespace cukekin::col {

// A primitive of kind `kind` and parameters p[0..2]; throws std::invalid_argument for
// non-finite or non-positive sizes and unknown kinds.
std::shared_ptr<coal::CollisionGeometry> make_shape(std::int32_t kind, const double* p);

// A mesh as coal's BVH of oriented boxes (what pinocchio.buildGeomFromUrdf loads a URDF's
// mesh into), from the next vertices and triangles of `shapes`; `vertex`, `triangle`: where
// they start, advanced past them. Throws std::invalid_argument for a bad mesh.
std::shared_ptr<coal::CollisionGeometry> make_mesh(const Shapes& shapes, const double* p,
                                                   std::size_t& vertex, std::size_t& triangle);

// The triangles of a mesh (nt of them, indices below nv checked) that the checker keeps: 3
// indices each, those of positive area in double (every side's cross product with the next
// non-zero, and twice its area over 64 ulps of its longest side squared: one collinear but
// for rounding counts as zero-area). coal's sphere-triangle test normalises a zero-area triangle's normal to 0 and
// then calls any sphere its traversal reaches colliding (4 m away, at a penetration of the
// sphere's radius, in its distance too), so such a triangle is left out of coal's BVH and of
// every bound, ball and witness built from the mesh: the mesh is its triangles of positive
// area (docs/collisions.md). Throws std::invalid_argument where none has any.
std::vector<std::int32_t> kept_triangles(const double* vertices, const std::int32_t* triangles,
                                         std::size_t nt);

// [m] added to the margin of the tests on hulls: GJK's answers are good to ~1e-6 m, and a
// hull test must never call a pair apart that coal's test of the meshes would not.
inline constexpr double kHullSlack = 1e-5;

// A yes/no collision request, as Pinocchio's GeometryData makes them (coal::NO_REQUEST): no
// contact asked, so coal runs no EPA after GJK finds an overlap (with a margin >= 0; a
// negative margin needs the depth, and coal computes it anyway).
inline coal::CollisionRequest yes_no_request() {
  coal::CollisionRequest request(coal::NO_REQUEST, 1);
  return request;
}

// How far above its margin [m] a yes/no answer of "free" is not taken as coal's: GJK
// without EPA ends where its estimate of the distance is within its tolerance (1e-6 m by
// default), and there it may call shapes free that overlap (boxes, cylinders and meshes
// that overlap by up to 0.2 mm were seen called free with a distance bound of 6e-7 m:
// coal's distance, and its contact request, find them overlapping). Ten tolerances: every
// such answer seen had a bound below one.
inline double yes_no_unsure(const coal::CollisionRequest& request) {
  return 10 * request.gjk_tolerance;
}

// coal's collision of two placed shapes under a yes/no `request`: its answer where it is
// "colliding", or "free" by more than yes_no_unsure past the margin; else coal's signed
// distance (GJK, then EPA where the shapes overlap) below the margin. (Not the contact
// request: it calls shapes 1e-6 m apart, within GJK's tolerance, colliding, where the
// exact tests of primitives call them apart.)
inline bool collides(const coal::CollisionGeometry* a, const coal::Transform3s& ta,
                     const coal::CollisionGeometry* b, const coal::Transform3s& tb,
                     const coal::CollisionRequest& request) {
  coal::CollisionResult result;
  coal::collide(a, ta, b, tb, request, result);
  if (result.isCollision()) return true;
  if (request.enable_contact ||
      result.distance_lower_bound > request.security_margin + yes_no_unsure(request))
    return false;
  coal::DistanceRequest exact;
  exact.gjk_tolerance = request.gjk_tolerance;
  coal::DistanceResult distance;
  coal::distance(a, ta, b, tb, exact, distance);
  // Below the margin: a distance of exactly 0 is GJK's "within my tolerance" (two boxes
  // 1e-6 m apart get it), an overlap gets EPA's negative depth.
  return !(distance.min_distance >= request.security_margin);  // NaN: colliding
}
inline bool collides(const coal::CollisionObject* a, const coal::CollisionObject* b,
                     const coal::CollisionRequest& request) {
  return collides(a->collisionGeometryPtr(), a->getTransform(), b->collisionGeometryPtr(),
                  b->getTransform(), request);
}

// GJK's early stop for a test within `margin` [m]: GJK ends as soon as it proves the
// shapes farther apart than this (a separating plane: a lower bound on the distance), where
// it would go on to converge on the distance itself. A distance proven above it is above
// the margin, so the answer is the one GJK gives when it converges: only its time changes.
// (coal's early-stopped distance is that lower bound, net of the shapes' swept radii.)
inline double early_break(double margin) { return std::max(margin, 0.0) + 1e-9; }

// The convex hull of a mesh's vertices (qhull, through coal, its facets kept: a
// coal::Convex<Triangle>), or nullptr when qhull fails (a flat mesh): that mesh then goes
// to coal's mesh test directly.
std::shared_ptr<coal::CollisionGeometry> hull_of(coal::CollisionGeometry& shape);

// A mesh's deep hull: a convex solid inside the mesh's solid, and the mesh's probes.
//
// Planes n . x <= o (n a unit normal of a hull facet, o the most any vertex reaches along
// it) hold the mesh; depth(x) = min over them of o - n . x. On a triangle T of the mesh,
// depth is at most H_T = min over planes of the most o - n . v over T's corners (each
// plane's term is affine, so largest at a corner), so the whole surface lies within
// H = max H_T (rounded up) of depth 0: the set D = {depth > H} is convex, misses every
// triangle, and the mesh's winding number is one value on it. An inner ball's centre
// (inner.hpp: a point of non-zero winding number) in D makes that value non-zero: D lies
// in the mesh's solid. For a convex mesh H is ~0 and D its hull; for the Panda's links
// (vertices up to 1 mm outside their neighbours' planes) H is a few mm.
//
// The proof it serves (CheckerImpl::crossed): a connected surface with a point in D (so
// inside the closed mesh) and a point outside the mesh's box (so outside it) crosses the
// mesh's triangles, so some pair of triangles meets: coal's test of the two meshes reports
// a collision, as it does for any margin >= 0.
struct DeepHull {
  std::vector<Vec3s> normals;   // unit, the mesh's frame; empty: no D (not closed, flat...)
  std::vector<double> offsets;  // x is in D (kWitnessDepth deep) when n . x < offset for all
  // The probes: the vertices of the mesh's largest connected part (triangles sharing a
  // vertex index), the mesh's frame: a path along its edges joins any two of them.
  std::vector<Vec3s> probes;
  double depth = 0;  // H [m]
};

// Points of a primitive's solid (kind and parameters p, checker.hpp's codes) in its frame,
// written to out (kPrimitivePoints at most): its centre, a box's corners, points along a
// capsule's or cylinder's axis, a sphere's poles. Returns how many.
inline constexpr std::size_t kPrimitivePoints = 16;
std::size_t primitive_points(std::int32_t kind, const double* p, Vec3s* out);

// The most facets a deep hull keeps (a hull of more gets none: each probe's test reads
// every plane) and the most probes a mesh gets (evenly through its largest part's vertices:
// any of them joins any other along the surface): a test of two meshes reads at most
// kDeepProbes x kDeepPlanes planes, where coal's traversal of their triangles costs more.
inline constexpr std::size_t kDeepPlanes = 512, kDeepProbes = 256;

// The deep hull of a mesh (its vertices nv x 3 and triangles nt x 3, indices checked by
// the caller) from its hull (hull_of; nullptr: no D) and inner balls.
DeepHull deep_hull_of(const coal::CollisionGeometry* hull, const double* vertices,
                      std::size_t nv, const std::int32_t* triangles, std::size_t nt,
                      const std::vector<Ball>& inner);

// A row of 12 (rotation row-major, then translation) as a coal transform.
coal::Transform3s placement(const double* m);

}  // namespace cukekin::col

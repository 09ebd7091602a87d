// Conservative sphere models of the arm's shapes and the tests that prune with them.
//
// Each arm shape gets a three-level model, built once by the Checker: a few coarse balls
// that together hold the whole shape, under each coarse ball fine ones that hold the
// same part of the shape (the part the coarse ball was built about), and under each fine
// ball leaves that hold its part again. The guarantee, which tests/test_collision_spheres.py
// and tests/test_collision_leaf_balls.py prove: every point of a primitive, and every
// triangle of a mesh (so every vertex), lies inside a coarse ball, inside a fine ball of
// the same coarse ball and inside a leaf of that fine ball. Radii are rounded up (a relative 1e-12 and 1e-12 m), so that placing a ball
// in floating point never leaves a point outside.
//
// A pair whose balls are apart by more than the margin (and a slack of 1e-9 m that leaves
// the borderline cases to coal) is proven free; these tests never prove a collision (the
// fused kernel's inner balls do, inner.hpp), so the
// checker's answer is coal's exact one whatever they say.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <coal/data_types.h>

#include "collision/bounds.hpp"
#include "collision/checker.hpp"

namespace cukekin::col {

// [m] a ball test must beat the margin by to prove a pair apart: well above the rounding
// of the placements (~1e-15 m), far below coal's tolerances.
inline constexpr double kBallSlack = 1e-9;

struct Ball {
  Vec3s center = Vec3s::Zero();  // in the shape's frame (placed: in the base frame)
  double radius = 0;
};

struct SphereModel {
  std::vector<Ball> coarse;
  std::vector<Ball> fine;
  std::vector<std::uint32_t> first;  // coarse i's fine balls: [first[i], first[i + 1])
  // The leaf level: fine j's leaves [leaf_first[j], leaf_first[j + 1]), tight balls (of
  // mm on the Panda's links) that hold the same part of the shape as fine ball j. The
  // fused kernel tests them only where a fine ball is not apart.
  std::vector<Ball> leaf;
  std::vector<std::uint32_t> leaf_first;
  // A mesh's witnesses, points on its triangles, by leaf: leaf k's are [witness_first[k],
  // witness_first[k + 1]) (empty for a primitive: witness_first empty). One deep inside a
  // solid primitive proves the mesh colliding with it (coal tests the triangles).
  std::vector<Vec3s> leaf_witness;
  std::vector<std::uint32_t> witness_first;
};

// The model of a shape of kind `kind` and parameters p (checker.hpp's codes); a mesh's
// vertices (nv x 3) and triangles (nt x 3, indices checked by the caller) in its frame.
SphereModel spheres_of(std::int32_t kind, const double* p, const double* vertices,
                       std::size_t nv, const std::int32_t* triangles, std::size_t nt);

// A scene shape as the sphere tests see it: a primitive exactly, a mesh by its outer
// capsule, and its axis-aligned box in the base frame.
struct SceneShape {
  std::int32_t kind = SHAPE_SPHERE;
  coal::Matrix3s rotation = coal::Matrix3s::Identity();  // shape to base
  Vec3s translation = Vec3s::Zero();
  double p[3] = {0, 0, 0};
  Bound bound;      // a mesh's outer capsule
  Segment segment;  // placed
  Vec3s lo = Vec3s::Zero(), hi = Vec3s::Zero();  // the box [m], base frame
};

SceneShape scene_shape(std::int32_t kind, const double* p, const coal::Matrix3s& rotation,
                       const Vec3s& translation, const Bound& bound, const Vec3s& lo,
                       const Vec3s& hi);

// A lower bound [m] on the signed distance from `point` (base frame) to the shape: minus
// at least the depth inside a primitive (exact for one), so that it bounds negative margins.
double distance_below(const SceneShape& s, const Vec3s& point);

// The signed distance [m] from `point` (base frame) to a primitive (negative inside, exact
// to rounding); +inf for a mesh (no proof from it).
double signed_distance(const SceneShape& s, const Vec3s& point);

// [m] how deep a mesh vertex must lie inside a solid primitive to prove a collision without
// coal: far beyond GJK's tolerance (1e-6 m), so that coal's test of the vertex's triangles
// against the primitive is sure to report it.
inline constexpr double kWitnessDepth = 1e-4;

// Up to `count` vertices of a mesh (those on its triangles, evenly through the list): the
// witnesses a collision is proven by when one lies deep inside a solid primitive.
std::vector<Vec3s> witnesses_of(const double* vertices, std::size_t nv,
                                const std::int32_t* triangles, std::size_t nt, std::size_t count);

// The model placed: `coarse`, `fine` receive the balls in the base frame.
inline void place_balls(const std::vector<Ball>& local, const coal::Matrix3s& rotation,
                        const Vec3s& translation, Ball* out) {
  for (std::size_t i = 0; i < local.size(); ++i)
    out[i] = Ball{rotation * local[i].center + translation, local[i].radius};
}

// Whether the placed balls prove the shape apart from `s` by more than `margin`. A
// negative margin (a penetration depth, on primitives) counts as 0: the balls bound the
// shape's distance, not its penetration (each ball may need a different way out), so
// balls apart prove only the shapes apart.
bool balls_apart(const SphereModel& m, const Ball* coarse, const Ball* fine,
                 const SceneShape& s, double margin);

// Whether the placed balls of two arm shapes prove them apart by more than `margin`.
bool balls_apart(const SphereModel& ma, const Ball* coarse_a, const Ball* fine_a,
                 const SphereModel& mb, const Ball* coarse_b, const Ball* fine_b, double margin);

}  // namespace cukekin::col

// Inner balls: balls that lie inside an arm shape, so that one reaching into a scene shape
// proves a collision without coal (the fused kernel's hits, fused.hpp).
//
// A primitive's balls lie inside its solid exactly (coal tests primitives solid against
// solid). A mesh is different: coal tests its triangles (a BVHModel is a surface), so a
// scene shape wholly inside a link mesh is free to coal. A mesh gets inner balls only when
// its triangles close (every edge, its vertices matched by position, is crossed once each
// way): then the winding number is an integer, constant off the surface, 0 outside the
// mesh's box, and a ball about a point of non-zero winding number, of a radius below its
// distance to the triangles, lies inside the mesh's solid. A convex scene shape that meets
// that ball and also reaches outside the mesh's box crosses the surface (the segment
// between the two points lies in it), so some triangle meets it: a collision coal reports.
// tests/test_collision_inner.py checks the balls (inside, away from every triangle) and
// the kernel's hits against coal.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "collision/fused.hpp"
#include "collision/spheres.hpp"

namespace cukekin::col {

// An inner ball's hit (fused.hpp's kInnerDepth) asks as much depth as a witness vertex's.
static_assert(kInnerDepth == kWitnessDepth, "one depth for the proofs of a collision");

// The most inner balls a shape gets: each costs the kernel one distance per near pair.
inline constexpr std::size_t kInnerBalls = 8;

// Balls (in the shape's frame) inside the shape of kind `kind` and parameters p
// (checker.hpp's codes); a mesh's vertices (nv x 3) and triangles (nt x 3, indices checked
// by the caller). None for a mesh that does not close, is not finite, or is too big to
// search (over kInnerTriangles triangles).
std::vector<Ball> inner_balls(std::int32_t kind, const double* p, const double* vertices,
                              std::size_t nv, const std::int32_t* triangles, std::size_t nt);

// The most triangles a mesh may have for its inner balls to be searched, and the most
// point-triangle distances the search computes (a quarter of that in winding numbers),
// once per Checker.
inline constexpr std::size_t kInnerTriangles = 1 << 15;
inline constexpr double kInnerWork = 5e5;

// Whether the triangles close: each undirected edge (vertices matched by their coordinates)
// is used as often in one direction as in the other.
bool closed_surface(const double* vertices, std::size_t nv, const std::int32_t* triangles,
                    std::size_t nt);

}  // namespace cukekin::col

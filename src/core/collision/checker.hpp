// Batched collision checks of an arm's geometry against a scene and itself, on coal.
//
// This header is free of Pinocchio and coal: the bindings include it without compiling
// their templates. The arm's shapes ride on Pinocchio joints (a placement in the joint's
// frame each); the scene's shapes are fixed in the base frame and kept in coal's dynamic
// AABB tree (broad phase), so that a query visits only the obstacles near a link. Every
// kernel takes row-major spans, fills outputs the caller allocated and never throws
// inside its loop.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/cancel.hpp"
#include "pinocchio/arm.hpp"

namespace cukekin::col {

// Shape kinds and their three parameters (the Python layer uses the same codes).
enum ShapeKind : std::int32_t {
  SHAPE_SPHERE = 0,    // radius
  SHAPE_BOX = 1,       // full side lengths x, y, z
  SHAPE_CAPSULE = 2,   // radius, length of the axis (along the shape's z)
  SHAPE_CYLINDER = 3,  // radius, length (along z)
  SHAPE_MESH = 4,      // vertex count, triangle count: the next ones of Shapes' mesh arrays
};

// GJK's convergence tolerance [m] of the distance queries (coal's default is 1e-6): distances
// come out well inside the 1e-6 m the checker promises.
inline constexpr double kGJKTolerance = 1e-8;

struct Shapes {           // n shapes, row-major
  const std::int32_t* kinds = nullptr;     // n
  const double* params = nullptr;          // n x 3
  const double* placements = nullptr;      // n x 12: rotation (row-major 3x3), translation
  const std::int32_t* joints = nullptr;    // n Pinocchio joint indices (arm only)
  std::size_t n = 0;
  // The meshes' vertices [m] in their shapes' frames and triangles (vertex indices within
  // their mesh), concatenated in the order of the mesh shapes. The scene's meshes take the
  // ones after the arm's: its Shapes hold the same arrays as the arm's.
  const double* vertices = nullptr;        // vertex_count x 3
  std::size_t vertex_count = 0;
  const std::int32_t* triangles = nullptr;  // triangle_count x 3
  std::size_t triangle_count = 0;
  // The inner balls (inner.hpp) of shapes [0, inner_count), already computed (the Robot's
  // links: pin::ArmGeometry::Derived), as rows x, y, z, radius [m]; the rest are computed.
  const std::vector<double>* inner = nullptr;
  std::size_t inner_count = 0;
};

struct CheckerImpl;

// How free() prunes before coal's exact test of a pair (every choice gives coal's answer):
// spheres: boxes, capsule bounds and the sphere models (spheres.hpp); capsules: the AABB
// tree and capsule bounds only (the checker before the sphere models); none: coal on every
// pair (the reference the tests compare with); unfused: spheres without the fused kernel
// (fused.hpp) in front, one configuration at a time (the path before it, for benchmarks);
// fused: spheres with the fused kernel on every block (spheres lets it sit out where it
// decides few rows: the tests' way to run it everywhere).
enum class Prune : std::int32_t { spheres = 0, capsules = 1, none = 2, unfused = 3, fused = 4 };

// Thrown by the constructor when its Cancel said stop.
struct Cancelled {};

class Checker {
 public:
  // robot: the arm (its model is copied, in memory: the Checker outlives no Robot it needs);
  // the arm's shapes ride on its joints and q is the robot's own (nq: a mimic joint takes no
  // entry, Pinocchio's kinematics expand it). pairs: p x 2 arm-shape indices checked against
  // each other (self-collision). Throws std::invalid_argument on a bad shape or index
  // (before any kernel runs), and Cancelled once `cancel` (maybe nullptr) says stop: it is
  // asked between shapes and while coal's tree is built.
  Checker(const pin::Robot& robot, const Shapes& arm, const Shapes& scene,
          const std::int32_t* pairs, std::size_t pair_count, Cancel* cancel = nullptr);
  // The arm's shapes from the Robot: `links`, its collision geometry (Robot::keep_geometry,
  // built once per arm and shared by its checkers), then `tool`'s (the end-effector's, on
  // the robot's joints; a tool mesh reads the tool Shapes' own vertices and triangles), and
  // the scene's (its meshes read the scene Shapes' own arrays). pairs index the arm's
  // shapes in that order. Throws as the constructor above, and std::invalid_argument when
  // `links` was kept by another model than robot's.
  Checker(const pin::Robot& robot, const pin::ArmGeometry& links, const Shapes& tool,
          const Shapes& scene, const std::int32_t* pairs, std::size_t pair_count,
          Cancel* cancel = nullptr);
  ~Checker();
  Checker(Checker&&) noexcept;

  int nq() const;
  std::size_t arm_count() const;
  std::size_t scene_count() const;

  // With a cancel (common/cancel.hpp) both batches return early once it says stop, the rows
  // not done left unspecified.
  // out[i] = 1 when no scene pair (and, with self, no self pair) is closer than margin.
  // extra (nullptr: none): n x (arm_count + pair_count) margins [m] added to margin, per row
  // one per arm shape (its scene pairs), then one per self pair (the pairs' order).
  // skip (nullptr: none): n x 2 scene rows [first, end) each row leaves out (0 <= first <=
  // end <= scene_count, checked by the binding): the obstacle the gripper may touch.
  void free(const double* q, std::size_t n, double margin, bool self, std::uint8_t* out,
            Cancel* cancel = nullptr, const double* extra = nullptr,
            const std::int32_t* skip = nullptr, Prune prune = Prune::spheres) const;
  // The sphere model of arm shape g (spheres.hpp): balls as rows (x, y, z, radius) [m] in
  // the shape's frame, coarse then fine, and the fine balls' groups ([first[i], first[i+1])
  // under coarse ball i).
  std::vector<double> balls(std::size_t g, bool fine) const;
  std::vector<std::uint32_t> ball_groups(std::size_t g) const;
  // Its leaves (the same rows) and their groups ([first[j], first[j+1]) under fine ball j).
  std::vector<double> leaf_balls(std::size_t g) const;
  std::vector<std::uint32_t> leaf_groups(std::size_t g) const;
  // Arm shape g's inner balls (inner.hpp: inside its solid, none for a mesh that does not
  // close) as rows (x, y, z, radius) [m] in the shape's frame.
  std::vector<double> inner_balls(std::size_t g) const;
  // Arm shape g's deep hull (shapes.hpp's DeepHull: a convex solid inside a closed mesh) as
  // rows (nx, ny, nz, offset) in the shape's frame, x inside when n . x < offset for every
  // row; none for a primitive or a mesh without one.
  std::vector<double> deep_hull(std::size_t g) const;
  std::size_t pair_count() const;
  // Whether the fused kernel (fused.hpp) runs in front of free's exact path: every joint of
  // the model is revolute or prismatic (or a mimic of one).
  bool fused() const;
  // What the fused kernel alone says of each row of q (n x nq): out[i] = 0 proven free,
  // 1 open (left to the exact path), 2 proven colliding (fused.hpp's FusedVerdict); all 1
  // when it is unusable. What the benchmarks report as its share, and what the tests hold
  // to coal's answers.
  void fused_verdicts(const double* q, std::size_t n, double margin, bool self,
                      std::uint8_t* out) const;
  // Whether an arm or scene shape is a mesh (coal takes no negative margin on one).
  bool meshes() const;
  // free for one configuration (nq values), on the calling thread (no thread count read, no
  // threads started, no cancel: ~1 us to ~1 ms): the planner's call and free(q) of one q.
  // extra (nullptr: none): the arm_count + pair_count margins of free's rows.
  bool free_one(const double* q, double margin, bool self, const double* extra = nullptr) const;
  // The rows of an edge in order (n x nq, on the calling thread, as free_one): the index of
  // the first row not free, n when all are. extra (nullptr: none): n x (arm_count +
  // pair_count) margins, free_one's per row. The rows after the first not free are not
  // checked (the planner's early exit along an edge). With a cancel that says stop it
  // returns early, its answer unspecified (the binding raises).
  std::size_t first_not_free(const double* q, std::size_t n, double margin, bool self,
                             const double* extra = nullptr, Cancel* cancel = nullptr) const;
  // out[i * pair_count + p] = 1 when self pair p of configuration i (n x nq) is in contact:
  // coal's exact check of the two shapes, no margin, nothing pruned (the per-pair answers
  // that sampling self-collision pairs needs; free stops at the first).
  void self_hits(const double* q, std::size_t n, std::uint8_t* out, Cancel* cancel = nullptr) const;
  // distance[i]: the smallest signed distance [m] over the scene pairs (and self pairs);
  // arm[i], other[i]: the pair (other >= 0: a scene shape; other < 0: arm shape -1 - other);
  // +inf and -1, -1 when there is no pair at all.
  void clearance(const double* q, std::size_t n, bool self, double* distance,
                 std::int32_t* arm, std::int32_t* other, Cancel* cancel = nullptr) const;

 private:
  struct Joined;  // the Robot's shapes, the tool's and the scene's in one set of arrays
  Checker(const pin::Robot& robot, const Joined& joined, const std::int32_t* pairs,
          std::size_t pair_count, Cancel* cancel);
  std::unique_ptr<CheckerImpl> impl_;
};

}  // namespace cukekin::col

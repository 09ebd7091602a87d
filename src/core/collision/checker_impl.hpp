// What a Checker holds (checker.hpp's CheckerImpl) and what one thread's queries need.
// Internal to the collision kernels: it includes Pinocchio and coal.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include <coal/broadphase/broadphase_dynamic_AABB_tree.h>
#include <coal/collision_object.h>

#include "collision/bounds.hpp"
#include "collision/checker.hpp"
#include "collision/fused.hpp"
#include "collision/shapes.hpp"
#include "collision/spheres.hpp"
#include "pinocchio/multibody/data.hpp"
#include "pinocchio/multibody/model.hpp"

namespace cukekin::col {

// Scenes of up to this many rows are scanned row by row (boxes, then bounds, then balls);
// larger ones (clouds) through coal's AABB tree.
inline constexpr std::size_t kScanRows = 64;

// The self pairs (count x 2 arm-shape indices) checked: throws std::invalid_argument for an
// index out of [0, arm_count) or a shape paired with itself (pairs.cpp).
std::vector<std::pair<std::size_t, std::size_t>> self_pairs(const std::int32_t* pairs,
                                                            std::size_t count,
                                                            std::size_t arm_count);

struct CheckerImpl;
// The fused kernel's tables of a built Checker (fused_of.cpp).
Fused fused_of(const CheckerImpl& c);

// A pair the bounds left to coal: an arm shape and a scene shape (other >= 0) or another
// arm shape (-1 - other), with the count of meshes in it (the narrow phase's cost class).
struct Candidate {
  std::int32_t arm = -1, other = -1, meshes = 0;
  std::int32_t pair = -1;  // a self pair's index (its margin), -1 for a scene pair
  double outer = 0;  // the outer capsules' distance [m]: the deeper they overlap, the likelier
  bool operator==(const Candidate& c) const { return arm == c.arm && other == c.other; }
};

struct CheckerImpl {
  ::pinocchio::Model model;
  std::vector<std::shared_ptr<coal::CollisionGeometry>> arm_shapes;
  std::vector<coal::Transform3s> arm_placements;
  std::vector<::pinocchio::JointIndex> arm_joints;
  std::vector<Bound> arm_bounds;
  std::vector<SphereModel> arm_spheres;
  // Balls inside each arm shape (inner.hpp; none for a mesh that does not close), its frame.
  std::vector<std::vector<Ball>> arm_inner;
  // A mesh's witness vertices (spheres.hpp) in its frame: shape g's are
  // [witness_first[g], witness_first[g + 1]); none for a primitive.
  std::vector<Vec3s> witnesses;
  std::vector<std::size_t> witness_first;
  // Each arm primitive as the witness tests see it (its placement set per configuration).
  std::vector<SceneShape> arm_solids;
  // Each arm shape's local box (coal's aabb_local, grown by 1e-9 m against rounding).
  std::vector<Vec3s> box_center, box_half;
  std::vector<std::size_t> coarse_first, fine_first;  // each shape's balls in Work's arrays
  std::vector<std::int32_t> arm_meshes;  // 1 for a mesh shape, 0 for a primitive
  // A mesh's convex hull (nullptr for a primitive): hulls apart prove the meshes apart for
  // a few GJK steps, where coal's test of the meshes walks their bounding volumes.
  std::vector<std::shared_ptr<coal::CollisionGeometry>> arm_hulls;
  // A mesh's deep hull (shapes.hpp: a convex solid inside a closed mesh) and probes; empty
  // for a primitive.
  std::vector<DeepHull> arm_deep;
  std::vector<std::unique_ptr<coal::CollisionObject>> scene;  // user data: 1 + index
  std::vector<Bound> scene_bounds;
  std::vector<Segment> scene_segments;  // the scene's bounds, placed
  std::vector<SceneShape> scene_shapes;
  coal::DynamicAABBTreeCollisionManager tree;
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  Fused fused;  // the fused kernel's tables (fused.hpp); unusable: the exact path only

  // What one thread needs: its Data and the arm's shapes placed at its configuration.
  struct Work {
    ::pinocchio::Data data;
    std::vector<std::unique_ptr<coal::CollisionObject>> objects;
    std::vector<coal::CollisionObject*> arm;
    std::vector<coal::Transform3s> world;  // each arm shape's placement in the base frame
    std::vector<Segment> segments;         // the arm's bounds, placed
    std::vector<Vec3s> lo, hi;             // boxes about the arm's shapes [m], base frame
    std::vector<Ball> coarse, fine;        // the arm's balls, placed (fine: when asked)
    std::vector<char> fine_placed;
    std::vector<Vec3s> witnesses;  // placed, when asked
    std::vector<char> witnesses_placed;
    std::vector<char> bounds_placed;  // free_listed's: place_bounds done this row
    std::vector<Candidate> candidates;
    Candidate last;  // the pair that collided last on this thread (arm < 0: none)
    FusedScratch lanes;
    std::uint8_t verdict[kLanes] = {};  // the kernel's FusedVerdicts of a block
    // The kernel pays where the balls decide most rows and costs where they leave most to
    // the exact path (benchmarks/bench_collision.py's CollisionFused, its
    // track_rows_the_balls_decide_percent): rows it ran on and left open since the last
    // check (kFusedVerdict), and rows it sits out.
    std::size_t fused_rows = 0, fused_open = 0, fused_off = 0;
    explicit Work(const CheckerImpl& c);
  };

  // Works kept between calls (a pinocchio::Data and the arm's objects cost ~50 us to
  // build, more than a configuration's check): taken for a chunk, given back after it.
  mutable std::mutex pool_mutex;
  mutable std::vector<std::unique_ptr<Work>> pool;
  std::unique_ptr<Work> take() const;
  void give(std::unique_ptr<Work> w) const;

  // Forward kinematics and the arm's shapes placed: transforms, capsules, boxes, coarse
  // balls; with `objects`, coal's objects and their boxes too (the tree and clearance).
  void place(Work& w, const double* q, bool objects) const;
  // place()'s steps for shape g after the forward kinematics: its transform (w.world[g]),
  // then its capsule, coarse balls and box.
  void place_world(Work& w, std::size_t g) const;
  void place_bounds(Work& w, std::size_t g) const;
  const Ball* fine_of(Work& w, std::size_t g) const;
  // Whether a witness vertex of mesh g lies deeper than kWitnessDepth beyond the margin
  // inside the solid primitive s: a collision coal is sure to report.
  bool witnessed(Work& w, std::size_t g, const SceneShape& s, double margin) const;
  bool all_finite(const double* q) const;

  // Whether points (n, on one connected surface or in one convex solid, placed by rotation
  // and translation into the base frame) cross arm mesh a's surface at the placements of w:
  // one in a's deep hull, one outside a's box (shapes.hpp's DeepHull). A collision coal's
  // test of a reports at any margin >= 0 (queries.cpp).
  bool crossed(const Work& w, std::size_t a, const Vec3s* probes, std::size_t n,
               const coal::Matrix3s& rotation, const Vec3s& translation) const;
  // Whether coal finds the pair within the request's margin (queries.cpp).
  bool narrow(Work& w, const Candidate& c, const coal::CollisionRequest& request) const;
  // The capsule and ball tests of a pair: 1 within the margin, 0 apart, -1 ask coal.
  int bounded(Work& w, const Candidate& c, double margin, Prune prune) const;
  bool free_one(Work& w, const double* q, double margin, bool self, const double* extra,
                const std::int32_t* skip, Prune prune) const;
  // Whether the row is free, the fused kernel having proven every pair apart but the `count`
  // listed in `codes` (FusedScratch::open_codes' numbering): free_one's tests on those
  // alone, only the shapes they name placed (queries.cpp).
  bool free_listed(Work& w, const double* q, double margin, bool self, const double* extra,
                   const std::uint32_t* codes, std::size_t count) const;
  // coal on w.candidates (free_one's and free_listed's, sorted here): whether none collides.
  bool candidates_free(Work& w, double margin, const double* extra) const;
  // Rows [0, n) of an edge or a batch (n x nq) through the fused kernel, then the exact
  // path for the rows it leaves open (neither proven free nor colliding), in order: out[i] (nullptr: none) = 1 for a free
  // row. Returns the index of the first row not free (n: none), and with `stop` returns
  // there (the rows after it left unset). `always`: the kernel on every block (no sitting out).
  // `cancel` is asked between blocks: stopped, it returns n (the answer unspecified).
  std::size_t free_rows(Work& w, const double* q, std::size_t n, double margin, bool self,
                        const double* extra, std::uint8_t* out, bool stop,
                        bool always = false, Cancel* cancel = nullptr) const;
  bool free_exact(Work& w, const double* q, double margin, bool self, const double* extra,
                  const std::int32_t* skip) const;
  void clearance_one(Work& w, const double* q, bool self, double* distance, std::int32_t* arm,
                     std::int32_t* other) const;
};

}  // namespace cukekin::col

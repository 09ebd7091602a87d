// The fused kernel: forward kinematics of the arm's joints and the sphere tests of up to
// kLanes configurations at once, lanes across configurations (structure of arrays).
//
// For each block of rows it computes every joint's placement (Pinocchio's
// oMi[j] = oMi[parent] * jointPlacements[j] * M_j(q), written out for revolute and
// prismatic joints and their mimics), places each arm shape's bounding ball, coarse balls
// and, where a coarse ball meets an obstacle, its fine balls, and where a fine ball does,
// its leaves (spheres.hpp), and tests them
// against the scene's shapes (distance_below, a lower bound) and against the other shape
// of each self pair. A row whose balls all lie apart by more than its margin (and
// kBallSlack) is proven free. Where the outer balls leave a row open on a pair, and the
// other shape comes within the shape's inner_reach, the shape's inner balls (inner.hpp:
// inside its solid) are tested against the other shape if it is a primitive (a scene
// primitive, or the primitive of a self pair; a row proven free never is): one reaching
// past the margin into it by kInnerDepth proves the row colliding (a mesh's ball counts
// only when the primitive also reaches outside the mesh's box: coal tests a mesh's
// triangles, so a shape wholly inside it is free). Any other row is left open for the
// exact path (CheckerImpl::free_one: capsule bounds, witness vertices, coal). Both proofs
// hold for coal's test, so the answers stay coal's whatever this kernel says.
//
// Free of Pinocchio, coal and Eigen (the builder, fused_of in fused_of.cpp, reads the
// model): plain loops over lanes that vectorise in each build of CUKEKIN_DISPATCH
// (common/simd.hpp), compiled with -ffp-contract=off, so every SIMD path gives the same
// bits. A lane stops mattering once it is proven colliding; a block returns once all are.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

namespace cukekin::col {

// Configurations per block: 8 doubles fill one AVX-512 register, two AVX2 ones.
inline constexpr std::size_t kLanes = 8;

// The most leaves in a twig (Fused::twig).
inline constexpr std::size_t kTwigLeaves = 8;

// A joint's motion in the fused FK (the types it covers; any other leaves fused_of unusable).
enum class FusedMotion : std::uint8_t { kRevolute, kUnbounded, kPrismatic };

struct FusedJoint {
  std::size_t parent = 0;  // a joint before it (0: the universe, placed at the identity)
  FusedMotion motion = FusedMotion::kRevolute;
  std::size_t iq = 0;      // its (or its primary's, for a mimic) first q entry
  double scaling = 1, offset = 0;  // a mimic's angle: scaling * q + offset
  double axis[3] = {0, 0, 1};      // unit, in the joint's frame
  std::int8_t unit = -1;  // k where axis is exactly e_k (a rotation's short form), else -1
  double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, p[3] = {0, 0, 0};  // jointPlacements[j]
};

// An arm shape: its joint, placement in the joint's frame, a ball that holds all its
// coarse balls (in the joint's frame, as every ball of Fused: placed by the joint alone,
// the shape's own placement is composed only where a lane needs its solid) and its balls'
// ranges in Fused's arrays.
struct FusedShape {
  std::size_t joint = 0;
  double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, p[3] = {0, 0, 0};
  double center[3] = {0, 0, 0}, radius = 0;  // the bounding ball, in the joint's frame
  std::size_t coarse_first = 0, coarse_end = 0;
  bool fixed = false;  // on the universe: the same placement in every configuration
  // Its kind and parameters (checker.hpp's SHAPE_* codes): a primitive's exact distance
  // replaces its balls in a self pair with a shape of the other kind.
  std::int32_t kind = 4;
  double size[3] = {0, 0, 0};
  std::size_t inner_first = 0, inner_end = 0;  // its inner balls (inner.hpp) in Fused::inner
  // [m] from `center`, the farthest point of its inner balls (rounded up): a shape farther
  // than that from the centre (past the margin) meets none of them, and the kernel skips
  // their test.
  double inner_reach = 0;
  // A mesh's box [m] in its frame (coal's, grown by 1e-9 m): a primitive reaching outside
  // it is not wholly inside the mesh.
  double box_lo[3] = {0, 0, 0}, box_hi[3] = {0, 0, 0};
};

// A scene shape as the kernel tests it: x = rt * (point - t) in its frame (rt: the
// rotation's transpose, row-major). A mesh by its outer capsule, in the base frame.
struct FusedObstacle {
  std::int32_t kind = 0;  // checker.hpp's SHAPE_* codes
  double rt[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, t[3] = {0, 0, 0};
  double p[3] = {0, 0, 0};
  double center[3] = {0, 0, 0}, axis[3] = {0, 0, 1}, half = 0, radius = 0;  // a mesh's capsule
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // its box [m], base frame
};

// [m] a fixed shape's distance is lowered by: far above GJK's tolerance of the distance
// query (kGJKTolerance), so that "gap > margin" proves coal's collision test apart.
inline constexpr double kFixedSlack = 1e-6;

// [m] an arm shape placed beyond this on an axis (a prismatic joint at 1e155 m, say) is
// left to coal on every pair, by the kernel (its lane undecided) and by the exact path's
// bounds (CheckerImpl::free_one): there their arithmetic loses more than its slack to
// rounding, and squares overflow to inf, which reads as apart. Below it a placement's
// rounding stays under 1e-10 m.
inline constexpr double kFarPlaced = 1e4;

// [m] how far past the margin an inner ball must reach into a shape for a hit: far beyond
// GJK's and EPA's tolerances (1e-6 m) and the placements' rounding (~1e-12 m).
inline constexpr double kInnerDepth = 1e-4;

struct Fused {
  bool usable = false;  // every joint and shape is covered: the kernel may run
  std::size_t nq = 0;
  std::vector<FusedJoint> joints;  // the model's, joints[0] the universe (unused)
  std::vector<FusedShape> shapes;
  // Balls (x, y, z, radius) [m] in their shapes' joints' frames (the shape's placement
  // applied once here, radii rounded up, inner radii down, by 1e-12 relative and absolute):
  // coarse ball i's fine balls are [fine_first[i], fine_first[i + 1]).
  std::vector<double> coarse, fine;
  std::vector<std::size_t> fine_first;
  std::vector<double> inner;  // the shapes' inner balls (x, y, z, radius) [m]
  std::vector<FusedObstacle> scene;
  // Per shape (shapes x scene, row-major), the scene's shapes in the order of reach_gap
  // and reach_gap [m] ascending: a lower bound, over every configuration, on the distance
  // from the shape's bounding ball to that scene shape (from the chain's reach: revolute
  // joints turn about their origins, so a point stays within the sum of the links' offsets
  // of the chain's first joint; -inf where a prismatic or unbounded joint on the way leaves
  // the reach unbounded). The kernel stops at the first past its largest limit.
  std::vector<std::uint32_t> scene_order;
  std::vector<double> reach_gap;
  // The scene shapes' boxes [m] in each shape's order (shapes x 6 x scene: lo x, y, z, hi
  // x, y, z), so that one plain loop tests a shape's bounding balls against all of them.
  std::vector<double> scene_box;
  // Per self pair, the same bound on its bounding balls' gap (in the frame of the deepest
  // joint both shapes' chains share).
  std::vector<double> pair_reach_gap;
  // A fixed shape's (FusedShape::fixed) distance [m] to each scene shape, less kFixedSlack:
  // coal's, computed once (shapes x scene, row-major; -inf where it is not fixed).
  std::vector<double> fixed_gap;
  // And coal's distance itself (+inf where not fixed, not finite, or where coal's
  // collision test at that distance plus kInnerDepth / 2 finds the pair apart: GJK can
  // stop below the true distance): below the margin by kInnerDepth, it proves the pair
  // colliding.
  std::vector<double> fixed_distance;
  std::vector<std::size_t> pair_a, pair_b;  // the self pairs' shapes
  // Runs of self pairs that share shape a and whose b shapes hang from one joint (a
  // hand's boxes against a link, say): at a run's first pair p, run_end[p] its end (p + 1
  // elsewhere), run_joint[p] that joint and run_ball[4 p] (x, y, z, radius) [m] a ball in
  // its frame holding every b's bounding ball: a's bounding ball apart from it is apart
  // from each of theirs.
  std::vector<std::size_t> run_end, run_joint;
  std::vector<double> run_ball;
  // The leaf level (spheres.hpp), as coarse and fine: fine ball j's leaves (x, y, z,
  // radius) [m] in its shape's joint's frame are [leaf_first[j], leaf_first[j + 1]). Tested
  // only where fine ball j is not apart: all its leaves apart prove its part apart.
  std::vector<double> leaf;
  std::vector<std::size_t> leaf_first;
  // The leaves in twigs of up to kTwigLeaves (consecutive: neighbours in spheres.cpp's
  // split), each twig a ball (x, y, z, radius) [m] holding its leaves' balls: fine ball
  // j's twigs are [twig_first[j], twig_first[j + 1]), twig t's leaves [twig_leaf[t],
  // twig_leaf[t + 1]). A twig apart proves its leaves apart, so a near fine ball costs
  // its twigs and the leaves of the near ones, not all its leaves.
  std::vector<double> twig;
  std::vector<std::size_t> twig_first, twig_leaf;
  // A mesh's witnesses (spheres.hpp) by leaf, (x, y, z) [m] in its joint's frame: leaf k's
  // are [witness_first[k], witness_first[k + 1]) (none for a primitive). Tested only on
  // lanes the leaves leave open against a scene primitive: one past its margin by
  // kInnerDepth proves the row colliding.
  std::vector<double> witness;
  std::vector<std::size_t> witness_first;
};

// No pair (FusedScratch::last_hit).
inline constexpr std::uint32_t kNoPair = 0xffffffffu;

// FusedScratch::open_count of a lane whose open pairs are not listed: the whole row is
// left to the exact path (a shape beyond kFarPlaced, a non-finite row, a row after an
// edge's hit, more pairs than the list holds, or a block run without `record`).
inline constexpr std::uint32_t kOpenAll = 0xffffffffu;
// The most open pairs a lane's list holds (the Panda scene has 17 x 20 + 44 pairs).
inline constexpr std::size_t kOpenCap = 1024;

// Memory for a block's lanes, on 64-byte lines: a row of kLanes doubles is one line (one
// AVX-512 load), wherever the allocator would have put it.
template <class T>
struct LineAligned {
  using value_type = T;
  static constexpr std::align_val_t kLine{64};
  LineAligned() = default;
  template <class U>
  LineAligned(const LineAligned<U>&) noexcept {}  // NOLINT(google-explicit-constructor)
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kLine)); }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, kLine); }
  template <class U>
  bool operator==(const LineAligned<U>&) const noexcept { return true; }
  template <class U>
  bool operator!=(const LineAligned<U>&) const noexcept { return false; }
};
using LaneDoubles = std::vector<double, LineAligned<double>>;

// A thread's scratch memory for the kernel (sized by fused_scratch). What a block has
// placed is marked with its number (`block`): no flags to clear per block.
struct FusedScratch {
  LaneDoubles joints, shapes, bound, coarse, fine, inner, boxes;
  // The scene shapes a block's box leaves near a shape's bounding balls (indices in the
  // shape's order) and, per one of them, bit l: lane l's ball box near it.
  std::vector<std::uint32_t> near_list;
  std::vector<std::uint8_t> near_keep;  // per scene shape: near the block's box
  std::vector<std::int64_t> near_bits;
  // Per shape, the box of its bounding balls' centres over a block's lanes (lo x, y, z,
  // hi x, y, z; a NaN centre left out) and whether a centre was NaN.
  std::vector<double> centres;
  std::vector<std::uint8_t> centres_nan;
  std::vector<std::uint32_t> shape_placed, coarse_placed, fine_placed, inner_placed;
  std::uint32_t block = 0;
  // The pair whose inner balls proved the last single row (a block of one) colliding:
  // shape g and the k-th scene shape of its order as g * scene + k, self pair p as
  // shapes * scene + p (kNoPair: none). A single row tries it first; only the time depends
  // on it, never a verdict.
  std::uint32_t last_hit = kNoPair;
  // Per shape, the largest limit [m] its scene scan last read reach_gap with (NaN: none)
  // and how many scene shapes lay within it.
  std::vector<double> reach_grow;
  std::vector<std::uint32_t> reachable;
  // What a block run with `record` left open (fused_block): lane l's pairs the balls could
  // not prove apart, open_codes[l * open_cap + i] for i < open_count[l] (kOpenAll: the
  // whole row), each once or, for a one-row block, the pair tried first twice. A scene pair
  // is g * scene + k (arm shape g, scene shape k), self pair p is shapes * scene + p. Every
  // pair not listed is proven apart (by more than its margin: as free's).
  std::vector<std::uint32_t> open_codes;
  std::uint32_t open_count[kLanes] = {};
  std::uint32_t open_cap = 0;
  // The first pass's list of a one-row block, read by its second (which lists anew in
  // open_codes): leaf_codes[i] for i < leaf_count.
  std::vector<std::uint32_t> leaf_codes;
  std::uint32_t leaf_count = 0;
};
void fused_scratch(const Fused& f, FusedScratch& s);

// What the balls say of a row.
enum FusedVerdict : std::uint8_t {
  kFusedFree = 0,  // every pair apart: free
  kFusedOpen = 1,  // undecided: its exact check must run
  kFusedHit = 2,   // an inner ball reaches into a shape: colliding
};

// Rows [0, n) of q (n x nq, 1 <= n <= kLanes): verdict[l], row l's FusedVerdict. margin:
// as free's; extra (nullptr: none): n x (shapes + pairs) margins added per row, free's.
// A row that is not finite is left open (the caller's exact path decides it). first: the
// rows are an edge's and only its first row not free matters: the rows after one proven
// colliding are left open, unchecked. record: list each open row's undecided pairs in
// s.open_codes (its cost: a few more ball tests on the rows left open). Returns how many
// rows are open.
std::size_t fused_block(const Fused& f, FusedScratch& s, const double* q, std::size_t n,
                        double margin, bool self, const double* extra, std::uint8_t* verdict,
                        bool first = false, bool record = false);

}  // namespace cukekin::col

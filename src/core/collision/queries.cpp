// The queries of one configuration: placing the arm, pruning pairs, coal's narrow phase.
#include <algorithm>
#include <cmath>
#include <limits>

#include <coal/collision.h>
#include <coal/distance.h>

#include "collision/checker_impl.hpp"
#include "collision/shapes.hpp"
#include "pinocchio/algorithm/kinematics.hpp"

namespace cukekin::col {

namespace pn = ::pinocchio;
using coal::CollisionObject;
using coal::Transform3s;

namespace {

// The scene shapes near the query shape: stops at the first one that the bounds prove
// within the margin, keeps those they (and, with `spheres`, the balls) leave undecided as
// candidates for coal.
struct Bounded : coal::CollisionCallBackBase {
  double margin = 0;
  Candidate query;  // its arm and meshes
  const Bound* query_bound = nullptr;
  const Segment* query_segment = nullptr;
  const std::vector<Bound>* scene_bounds = nullptr;
  const std::vector<Segment>* scene_segments = nullptr;
  std::vector<Candidate>* candidates = nullptr;
  std::size_t skip_lo = 0, skip_hi = 0;  // scene rows [lo, hi) left out (the grasped fruit)
  const CheckerImpl* checker = nullptr;  // with Work and spheres: the ball tests too
  CheckerImpl::Work* work = nullptr;
  bool spheres = false;
  bool hit = false;
  bool collide(CollisionObject* a, CollisionObject* b) override {
    const CollisionObject* other = a->getUserData() == nullptr ? b : a;
    const auto k = reinterpret_cast<std::uintptr_t>(other->getUserData()) - 1;
    if (k >= skip_lo && k < skip_hi) return false;
    double outer = 0;
    const int known = bound_test(*query_bound, *query_segment, (*scene_bounds)[k],
                                 (*scene_segments)[k], margin, &outer);
    if (known == 1) {
      hit = true;
      return true;
    }
    if (known < 0) {
      const auto g = static_cast<std::size_t>(query.arm);
      if (spheres && balls_apart(checker->arm_spheres[g], &work->coarse[checker->coarse_first[g]],
                                 checker->fine_of(*work, g), checker->scene_shapes[k], margin))
        return false;
      candidates->push_back({query.arm, static_cast<std::int32_t>(k), query.meshes, -1, outer});
    }
    return false;
  }
};

// The nearest scene shape to the query shape (branch and bound on the tree's boxes).
struct Nearest : coal::DistanceCallBackBase {
  coal::DistanceRequest request;
  double best = std::numeric_limits<double>::infinity();
  const CollisionObject* other = nullptr;
  bool distance(CollisionObject* a, CollisionObject* b, coal::CoalScalar& dist) override {
    coal::DistanceResult result;
    coal::distance(a, b, request, result);
    if (result.min_distance < best) {
      best = result.min_distance;
      other = a->getUserData() == nullptr ? b : a;  // the scene's objects carry an index
    }
    dist = std::min<coal::CoalScalar>(dist, best);
    return false;
  }
};

// Every scene shape whose box overlaps the query's (grown by the best distance so far):
// the exact distance of each, keeping the smallest. A box farther than the best along
// some axis holds nothing nearer, so what the tree prunes cannot improve the result.
struct Within : coal::CollisionCallBackBase {
  coal::DistanceRequest request;
  double best = std::numeric_limits<double>::infinity();
  const CollisionObject* other = nullptr;
  bool collide(CollisionObject* a, CollisionObject* b) override {
    coal::DistanceResult result;
    coal::distance(a, b, request, result);
    if (result.min_distance < best) {
      best = result.min_distance;
      other = a->getUserData() == nullptr ? b : a;
    }
    return false;
  }
};

bool overlap(const Vec3s& alo, const Vec3s& ahi, const Vec3s& blo, const Vec3s& bhi,
             double grow) {
  return alo[0] - grow <= bhi[0] && blo[0] <= ahi[0] + grow && alo[1] - grow <= bhi[1] &&
         blo[1] <= ahi[1] + grow && alo[2] - grow <= bhi[2] && blo[2] <= ahi[2] + grow;
}

}  // namespace

void CheckerImpl::place(Work& w, const double* q, bool objects) const {
  const Eigen::Map<const Eigen::VectorXd> values(q, model.nq);
  pn::forwardKinematics(model, w.data, values);
  std::fill(w.fine_placed.begin(), w.fine_placed.end(), 0);
  std::fill(w.witnesses_placed.begin(), w.witnesses_placed.end(), 0);
  for (std::size_t g = 0; g < arm_shapes.size(); ++g) {
    place_world(w, g);
    place_bounds(w, g);
    if (objects) {
      w.arm[g]->setTransform(w.world[g]);
      w.arm[g]->computeAABB();
    }
  }
}

// One function for every caller, so that each sees the same bits (coal's transforms).
void CheckerImpl::place_world(Work& w, std::size_t g) const {
  const pn::SE3& joint = w.data.oMi[arm_joints[g]];
  const Transform3s& local = arm_placements[g];
  Transform3s& world = w.world[g];
  world.setRotation(joint.rotation() * local.getRotation());
  world.setTranslation(joint.rotation() * local.getTranslation() + joint.translation());
}

void CheckerImpl::place_bounds(Work& w, std::size_t g) const {
  const Transform3s& world = w.world[g];
  const Bound& b = arm_bounds[g];
  const Segment& s = w.segments[g] =
      place_bound(b, world.getRotation(), world.getTranslation());
  // The box of the outer capsule, cut by the box of the coarse balls: both hold the shape.
  const Vec3s reach = s.axis.cwiseAbs() * b.outer_half + Vec3s::Constant(b.outer_radius);
  Vec3s lo = s.center - reach, hi = s.center + reach;
  Ball* coarse = &w.coarse[coarse_first[g]];
  const SphereModel& m = arm_spheres[g];
  place_balls(m.coarse, world.getRotation(), world.getTranslation(), coarse);
  Vec3s blo = Vec3s::Constant(std::numeric_limits<double>::infinity()), bhi = -blo;
  for (std::size_t i = 0; i < m.coarse.size(); ++i) {
    blo = blo.cwiseMin(coarse[i].center - Vec3s::Constant(coarse[i].radius));
    bhi = bhi.cwiseMax(coarse[i].center + Vec3s::Constant(coarse[i].radius));
  }
  // And the box of the shape's own local box (coal's, exact for a mesh's vertices).
  const Vec3s middle = world.getRotation() * box_center[g] + world.getTranslation();
  const Vec3s half = world.getRotation().cwiseAbs() * box_half[g];
  w.lo[g] = lo.cwiseMax(blo).cwiseMax(middle - half);
  w.hi[g] = hi.cwiseMin(bhi).cwiseMin(middle + half);
}

const Ball* CheckerImpl::fine_of(Work& w, std::size_t g) const {
  Ball* fine = &w.fine[fine_first[g]];
  if (!w.fine_placed[g]) {
    place_balls(arm_spheres[g].fine, w.world[g].getRotation(), w.world[g].getTranslation(), fine);
    w.fine_placed[g] = 1;
  }
  return fine;
}

bool CheckerImpl::witnessed(Work& w, std::size_t g, const SceneShape& s, double margin) const {
  const std::size_t lo = witness_first[g], hi = witness_first[g + 1];
  if (lo == hi || s.kind == SHAPE_MESH) return false;
  if (!w.witnesses_placed[g]) {
    const coal::Matrix3s& r = w.world[g].getRotation();
    const Vec3s& t = w.world[g].getTranslation();
    for (std::size_t k = lo; k < hi; ++k) w.witnesses[k] = r * witnesses[k] + t;
    w.witnesses_placed[g] = 1;
  }
  const double limit = std::min(margin, 0.0) - kWitnessDepth;
  for (std::size_t k = lo; k < hi; ++k)
    if (signed_distance(s, w.witnesses[k]) < limit) return true;
  return false;
}

bool CheckerImpl::all_finite(const double* q) const {
  bool finite = true;
  for (int i = 0; i < model.nq; ++i) finite &= std::isfinite(q[i]);
  return finite;
}

namespace {

// Whether points p (n of them, on one connected surface or in one convex solid), placed in a
// mesh's frame by x = r p + t, cross the mesh's surface: one in its deep hull, one outside
// its box (center, half: its vertices' box grown by 1e-9 m, which holds its solid).
bool crosses(const DeepHull& deep, const Vec3s& center, const Vec3s& half, const Vec3s* p,
             std::size_t n, const coal::Matrix3s& r, const Vec3s& t) {
  bool inside = false, outside = false;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3s x = r * p[i] + t;
    if (!outside && ((x - center).cwiseAbs() - half).maxCoeff() > 0) {
      outside = true;
    } else if (!inside) {
      bool in = true;
      for (std::size_t k = 0; k < deep.normals.size() && in; ++k)
        in = deep.normals[k].dot(x) < deep.offsets[k];
      inside = in;
    }
    if (inside && outside) return true;
  }
  return false;
}

}  // namespace

bool CheckerImpl::crossed(const Work& w, std::size_t a, const Vec3s* probes, std::size_t n,
                          const coal::Matrix3s& rotation, const Vec3s& translation) const {
  const DeepHull& deep = arm_deep[a];
  if (deep.normals.empty() || n == 0) return false;
  // The probes in a's frame: x_a = R_a^T (R p + t - t_a).
  const coal::Matrix3s ra = w.world[a].getRotation().transpose();
  return crosses(deep, box_center[a], box_half[a], probes, n, ra * rotation,
                 ra * (translation - w.world[a].getTranslation()));
}

// With a mesh in the pair, the hulls first: they hold the meshes, so hulls apart by more
// than the margin (and a slack over GJK's tolerance) are a proof; only hulls that meet
// leave it to the meshes.
bool CheckerImpl::narrow(Work& w, const Candidate& c, const coal::CollisionRequest& request) const {
  const auto a = static_cast<std::size_t>(c.arm);
  const coal::CollisionGeometry* shape_a = arm_shapes[a].get();
  const Transform3s& at = w.world[a];
  const coal::CollisionGeometry* shape_b;
  const Transform3s* bt;
  const coal::CollisionGeometry* hull_b = nullptr;
  if (c.other >= 0) {
    const CollisionObject& o = *scene[static_cast<std::size_t>(c.other)];
    shape_b = o.collisionGeometryPtr();
    bt = &o.getTransform();
  } else {
    const auto b = static_cast<std::size_t>(-1 - c.other);
    shape_b = arm_shapes[b].get();
    bt = &w.world[b];
    hull_b = arm_hulls[b].get();
  }
  const coal::CollisionGeometry* hull_a = arm_hulls[a].get();
  if (hull_a != nullptr || hull_b != nullptr) {
    coal::CollisionRequest loose = request;
    loose.security_margin += kHullSlack;
    loose.distance_upper_bound = early_break(loose.security_margin);
    if (!collides(hull_a != nullptr ? hull_a : shape_a, at, hull_b != nullptr ? hull_b : shape_b,
                  *bt, loose))
      return false;
    // Surfaces that cross (two arm meshes, or an arm mesh and a primitive's solid): coal's
    // collision, without its traversal of the triangles (~70 us where meshes overlap deeply).
    if (request.security_margin >= 0) {
      Vec3s points[kPrimitivePoints];
      if (c.other >= 0) {  // arm mesh a, scene primitive k
        const SceneShape& k = scene_shapes[static_cast<std::size_t>(c.other)];
        if (k.kind != SHAPE_MESH &&
            crossed(w, a, points, primitive_points(k.kind, k.p, points), k.rotation, k.translation))
          return true;
      } else {
        const auto b = static_cast<std::size_t>(-1 - c.other);
        for (const auto& [m, o] : {std::pair{a, b}, std::pair{b, a}}) {  // m's deep hull, o's points
          if (arm_deep[m].normals.empty()) continue;
          const Transform3s& placed = w.world[o];
          const std::size_t n =
              arm_meshes[o] ? arm_deep[o].probes.size()
                            : primitive_points(arm_solids[o].kind, arm_solids[o].p, points);
          const Vec3s* from = arm_meshes[o] ? arm_deep[o].probes.data() : points;
          if (crossed(w, m, from, n, placed.getRotation(), placed.getTranslation())) return true;
        }
      }
    }
  }
  coal::CollisionRequest exact = request;
  exact.distance_upper_bound = early_break(request.security_margin);
  return collides(shape_a, at, shape_b, *bt, exact);
}

int CheckerImpl::bounded(Work& w, const Candidate& c, double margin, Prune prune) const {
  const auto a = static_cast<std::size_t>(c.arm);
  const bool spheres = prune == Prune::spheres;
  if (c.other >= 0) {
    const auto k = static_cast<std::size_t>(c.other);
    const int known =
        bound_test(arm_bounds[a], w.segments[a], scene_bounds[k], scene_segments[k], margin);
    if (known < 0 && spheres &&
        balls_apart(arm_spheres[a], &w.coarse[coarse_first[a]], fine_of(w, a), scene_shapes[k],
                    margin))
      return 0;
    return known;
  }
  const auto b = static_cast<std::size_t>(-1 - c.other);
  const int known = bound_test(arm_bounds[a], w.segments[a], arm_bounds[b], w.segments[b], margin);
  if (known < 0 && spheres &&
      balls_apart(arm_spheres[a], &w.coarse[coarse_first[a]], fine_of(w, a), arm_spheres[b],
                  &w.coarse[coarse_first[b]], fine_of(w, b), margin))
    return 0;
  return known;
}

// The bounds decide most pairs; coal checks the rest, the pair that collided last on this
// thread first (neighbouring configurations of a path, and the poses a planner samples,
// often share it). Each pair's answer is exact, so the order changes the time only.
// `extra` (nullptr: none): this row's margins [m] added to `margin`, one per arm shape
// (its scene pairs) then one per self pair. `skip` (nullptr: none): this row's scene rows
// [skip[0], skip[1]) left out (what the gripper may touch).
bool CheckerImpl::free_one(Work& w, const double* q, double margin, bool self,
                           const double* extra, const std::int32_t* skip, Prune prune) const {
  if (!all_finite(q)) return false;
  if (prune == Prune::none) return free_exact(w, q, margin, self, extra, skip);
  const std::size_t skip_lo = skip == nullptr ? 0 : static_cast<std::size_t>(skip[0]);
  const std::size_t skip_hi = skip == nullptr ? 0 : static_cast<std::size_t>(skip[1]);
  // Small scenes are scanned row by row on the boxes computed here; the tree needs coal's.
  const bool scan = prune == Prune::spheres && scene.size() <= kScanRows;
  place(w, q, !scan);
  for (const Transform3s& placed : w.world)  // beyond kFarPlaced the bounds round off: coal
    if (!(placed.getTranslation().cwiseAbs().maxCoeff() <= kFarPlaced))
      return free_exact(w, q, margin, self, extra, skip);
  const std::size_t shapes = arm_shapes.size();
  w.candidates.clear();
  if (scan) {
    for (std::size_t g = shapes; g-- > 0;) {
      const double m = extra == nullptr ? margin : margin + extra[g];
      const double grow = std::max(0.0, m) + kBallSlack;
      const Ball* coarse = &w.coarse[coarse_first[g]];
      const Ball* fine = nullptr;
      for (std::size_t k = 0; k < scene_shapes.size(); ++k) {
        const SceneShape& s = scene_shapes[k];
        if (!overlap(w.lo[g], w.hi[g], s.lo, s.hi, grow) || (k >= skip_lo && k < skip_hi))
          continue;
        // A fixed shape: coal's distance, computed once (fused_of.cpp), proves it apart.
        if (!fused.fixed_gap.empty() && fused.fixed_gap[g * scene_shapes.size() + k] > m) continue;
        double outer = 0;
        const int known =
            bound_test(arm_bounds[g], w.segments[g], scene_bounds[k], scene_segments[k], m, &outer);
        if (known == 1) return false;
        if (known == 0) continue;
        if (fine == nullptr) fine = fine_of(w, g);
        if (balls_apart(arm_spheres[g], coarse, fine, s, m)) continue;
        if (witnessed(w, g, s, m)) return false;
        w.candidates.push_back(
            {static_cast<std::int32_t>(g), static_cast<std::int32_t>(k), arm_meshes[g], -1, outer});
      }
    }
  } else if (!scene.empty()) {
    Bounded hit;
    hit.scene_bounds = &scene_bounds;
    hit.scene_segments = &scene_segments;
    hit.candidates = &w.candidates;
    hit.skip_lo = skip_lo;
    hit.skip_hi = skip_hi;
    hit.checker = this;
    hit.work = &w;
    hit.spheres = prune == Prune::spheres;
    for (std::size_t g = w.arm.size(); g-- > 0;) {
      CollisionObject* object = w.arm[g];
      hit.margin = extra == nullptr ? margin : margin + extra[g];
      const Vec3s grow = Vec3s::Constant(std::max(0.0, hit.margin));
      coal::AABB& box = object->getAABB();
      const coal::AABB own = box;  // the self pairs below grow one box of each pair
      box.min_ -= grow;
      box.max_ += grow;
      hit.query = {static_cast<std::int32_t>(g), 0, arm_meshes[g]};
      hit.query_bound = &arm_bounds[g];
      hit.query_segment = &w.segments[g];
      tree.collide(object, &hit);
      box = own;
      if (hit.hit) return false;
    }
  }
  if (self) {
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      const auto [a, b] = pairs[p];
      const double m = extra == nullptr ? margin : margin + extra[shapes + p];
      // Boxes apart by more than the margin: the shapes in them are too.
      if (scan) {
        if (!overlap(w.lo[a], w.hi[a], w.lo[b], w.hi[b], std::max(0.0, m) + kBallSlack)) continue;
      } else {
        const Vec3s grow = Vec3s::Constant(std::max(0.0, m));
        coal::AABB box = w.arm[a]->getAABB();
        box.min_ -= grow;
        box.max_ += grow;
        if (!box.overlap(w.arm[b]->getAABB())) continue;
      }
      double outer = 0;
      const int known =
          bound_test(arm_bounds[a], w.segments[a], arm_bounds[b], w.segments[b], m, &outer);
      if (known == 1) return false;
      if (known == 0) continue;
      if (prune == Prune::spheres &&
          balls_apart(arm_spheres[a], &w.coarse[coarse_first[a]], fine_of(w, a), arm_spheres[b],
                      &w.coarse[coarse_first[b]], fine_of(w, b), m))
        continue;
      if (prune == Prune::spheres && arm_meshes[a] + arm_meshes[b] == 1) {
        const std::size_t mesh = arm_meshes[a] ? a : b, solid = arm_meshes[a] ? b : a;
        SceneShape placed = arm_solids[solid];
        placed.rotation = w.world[solid].getRotation();
        placed.translation = w.world[solid].getTranslation();
        if (witnessed(w, mesh, placed, m)) return false;
      }
      w.candidates.push_back({static_cast<std::int32_t>(a), -1 - static_cast<std::int32_t>(b),
                              arm_meshes[a] + arm_meshes[b], static_cast<std::int32_t>(p), outer});
    }
  }
  return candidates_free(w, margin, extra);
}

bool CheckerImpl::candidates_free(Work& w, double margin, const double* extra) const {
  const std::size_t shapes = arm_shapes.size();
  // Pairs without a mesh first (cheap), then those with one, then two; in each class the
  // deepest overlap of the outer capsules first: a folded arm's links overlap deeply,
  // while a near miss (a wrist beside the gripper) costs coal the most and rarely collides.
  const auto first_mesh = std::stable_partition(w.candidates.begin(), w.candidates.end(),
                                                [](const Candidate& c) { return c.meshes == 0; });
  std::sort(first_mesh, w.candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.meshes != b.meshes ? a.meshes < b.meshes : a.outer < b.outer;
  });
  // The pair that collided last on this thread goes first, when the bounds left it to coal
  // here too: tested ahead of the others, never in their place, so that a row's answer
  // does not depend on the rows before it (a pair within GJK's tolerance of the margin may
  // be proven apart by a bound and called colliding by coal).
  const auto last = std::find(w.candidates.begin(), w.candidates.end(), w.last);
  if (last != w.candidates.end()) std::rotate(w.candidates.begin(), last, last + 1);
  coal::CollisionRequest request = yes_no_request();  // coal's own GJK tolerance
  for (const Candidate& c : w.candidates) {
    request.security_margin =
        extra == nullptr ? margin
                         : margin + (c.pair >= 0 ? extra[shapes + static_cast<std::size_t>(c.pair)]
                                                 : extra[static_cast<std::size_t>(c.arm)]);
    if (narrow(w, c, request)) {
      w.last = c;
      return false;
    }
  }
  return true;
}

// The same tests as free_one's on the listed pairs alone (the kernel proved the others
// apart), the arm's shapes placed as place() places them: only those the pairs name get
// their bounds and balls.
bool CheckerImpl::free_listed(Work& w, const double* q, double margin, bool self,
                              const double* extra, const std::uint32_t* codes,
                              std::size_t count) const {
  if (!all_finite(q)) return false;
  const Eigen::Map<const Eigen::VectorXd> values(q, model.nq);
  pn::forwardKinematics(model, w.data, values);
  const std::size_t shapes = arm_shapes.size(), scenes = scene_shapes.size();
  for (std::size_t g = 0; g < shapes; ++g) {
    place_world(w, g);
    // Beyond kFarPlaced the bounds round off: coal on every pair, as free_one.
    if (!(w.world[g].getTranslation().cwiseAbs().maxCoeff() <= kFarPlaced))
      return free_one(w, q, margin, self, extra, nullptr, Prune::spheres);
  }
  std::fill(w.fine_placed.begin(), w.fine_placed.end(), 0);
  std::fill(w.witnesses_placed.begin(), w.witnesses_placed.end(), 0);
  std::fill(w.bounds_placed.begin(), w.bounds_placed.end(), 0);
  const auto bounds = [&](std::size_t g) {
    if (!(w.bounds_placed[g] & 1)) {
      place_bounds(w, g);
      w.bounds_placed[g] |= 1;
    }
  };
  // A scene past kScanRows: free_one asks coal's tree, whose boxes (coal's, of the placed
  // objects) are the first test of a pair; a pair within GJK's tolerance of touching may be
  // apart there and colliding for GJK, so these rows take the same boxes.
  const bool scan = scenes <= kScanRows;
  const auto box = [&](std::size_t g, double m) {
    if (!(w.bounds_placed[g] & 2)) {
      w.arm[g]->setTransform(w.world[g]);
      w.arm[g]->computeAABB();
      w.bounds_placed[g] |= 2;
    }
    coal::AABB grown = w.arm[g]->getAABB();
    const Vec3s grow = Vec3s::Constant(std::max(0.0, m));
    grown.min_ -= grow;
    grown.max_ += grow;
    return grown;
  };
  w.candidates.clear();
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t code = codes[i];
    if (code < shapes * scenes) {
      const std::size_t g = code / scenes, k = code % scenes;
      const double m = extra == nullptr ? margin : margin + extra[g];
      bounds(g);
      const SceneShape& s = scene_shapes[k];
      if (scan) {
        if (!overlap(w.lo[g], w.hi[g], s.lo, s.hi, std::max(0.0, m) + kBallSlack)) continue;
        if (!fused.fixed_gap.empty() && fused.fixed_gap[code] > m) continue;
      } else if (!box(g, m).overlap(scene[k]->getAABB())) {
        continue;
      }
      double outer = 0;
      const int known =
          bound_test(arm_bounds[g], w.segments[g], scene_bounds[k], scene_segments[k], m, &outer);
      if (known == 1) return false;
      if (known == 0) continue;
      if (balls_apart(arm_spheres[g], &w.coarse[coarse_first[g]], fine_of(w, g), s, m)) continue;
      if (scan && witnessed(w, g, s, m)) return false;
      w.candidates.push_back(
          {static_cast<std::int32_t>(g), static_cast<std::int32_t>(k), arm_meshes[g], -1, outer});
      continue;
    }
    const std::size_t p = code - shapes * scenes;
    if (!self || p >= pairs.size()) continue;
    const auto [a, b] = pairs[p];
    const double m = extra == nullptr ? margin : margin + extra[shapes + p];
    bounds(a);
    bounds(b);
    if (scan) {
      if (!overlap(w.lo[a], w.hi[a], w.lo[b], w.hi[b], std::max(0.0, m) + kBallSlack)) continue;
    } else {
      box(b, 0.0);
      if (!box(a, m).overlap(w.arm[b]->getAABB())) continue;
    }
    double outer = 0;
    const int known =
        bound_test(arm_bounds[a], w.segments[a], arm_bounds[b], w.segments[b], m, &outer);
    if (known == 1) return false;
    if (known == 0) continue;
    if (balls_apart(arm_spheres[a], &w.coarse[coarse_first[a]], fine_of(w, a), arm_spheres[b],
                    &w.coarse[coarse_first[b]], fine_of(w, b), m))
      continue;
    if (arm_meshes[a] + arm_meshes[b] == 1) {
      const std::size_t mesh = arm_meshes[a] ? a : b, solid = arm_meshes[a] ? b : a;
      SceneShape placed = arm_solids[solid];
      placed.rotation = w.world[solid].getRotation();
      placed.translation = w.world[solid].getTranslation();
      if (witnessed(w, mesh, placed, m)) return false;
    }
    w.candidates.push_back({static_cast<std::int32_t>(a), -1 - static_cast<std::int32_t>(b),
                            arm_meshes[a] + arm_meshes[b], static_cast<std::int32_t>(p), outer});
  }
  // A pair listed twice (a one-row block's first pair) is asked of coal once.
  std::sort(w.candidates.begin(), w.candidates.end(), [](const Candidate& x, const Candidate& y) {
    return x.arm != y.arm ? x.arm < y.arm : x.other < y.other;
  });
  w.candidates.erase(std::unique(w.candidates.begin(), w.candidates.end()), w.candidates.end());
  return candidates_free(w, margin, extra);
}

// Every pair through coal, nothing pruned: the reference free_one must equal.
bool CheckerImpl::free_exact(Work& w, const double* q, double margin, bool self,
                             const double* extra, const std::int32_t* skip) const {
  place(w, q, true);
  const std::size_t shapes = arm_shapes.size();
  coal::CollisionRequest request = yes_no_request();
  for (std::size_t g = 0; g < shapes; ++g) {
    request.security_margin = extra == nullptr ? margin : margin + extra[g];
    for (std::size_t k = 0; k < scene.size(); ++k) {
      if (skip != nullptr && k >= static_cast<std::size_t>(skip[0]) &&
          k < static_cast<std::size_t>(skip[1]))
        continue;
      if (collides(w.arm[g], scene[k].get(), request)) return false;
    }
  }
  if (!self) return true;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    request.security_margin = extra == nullptr ? margin : margin + extra[shapes + p];
    if (collides(w.arm[pairs[p].first], w.arm[pairs[p].second], request))
      return false;
  }
  return true;
}

void CheckerImpl::clearance_one(Work& w, const double* q, bool self, double* distance,
                              std::int32_t* arm, std::int32_t* other) const {
  *distance = std::numeric_limits<double>::quiet_NaN();
  *arm = -1;
  *other = -1;
  if (!all_finite(q)) return;
  place(w, q, true);
  double best = std::numeric_limits<double>::infinity();
  coal::DistanceRequest request;
  request.gjk_tolerance = kGJKTolerance;
  if (self) {
    for (const auto& [a, b] : pairs) {
      // The distance of the boxes bounds the shapes' from below.
      if (w.arm[a]->getAABB().distance(w.arm[b]->getAABB()) >= best) continue;
      coal::DistanceResult result;
      coal::distance(w.arm[a], w.arm[b], request, result);
      if (result.min_distance < best) {
        best = result.min_distance;
        *arm = static_cast<std::int32_t>(a);
        *other = -1 - static_cast<std::int32_t>(b);
      }
    }
  }
  if (!scene.empty()) {
    // The end-effector's shapes (last) first: they are the likeliest to be nearest,
    // and a small best distance prunes the others' queries.
    for (std::size_t k = w.arm.size(); k-- > 0;) {
      CollisionObject* object = w.arm[k];
      const CollisionObject* found = nullptr;
      double found_distance = best;
      if (std::isfinite(best)) {
        Within within;
        within.request = request;
        within.best = best;
        coal::AABB& box = object->getAABB();
        const Vec3s grow = Vec3s::Constant(std::max(0.0, best));
        box.min_ -= grow;
        box.max_ += grow;
        tree.collide(object, &within);
        found = within.other;
        found_distance = within.best;
      } else {
        Nearest nearest;
        nearest.request = request;
        tree.distance(object, &nearest);
        found = nearest.other;
        found_distance = nearest.best;
      }
      if (found != nullptr && found_distance < best) {
        best = found_distance;
        *arm = static_cast<std::int32_t>(k);
        *other = static_cast<std::int32_t>(
            reinterpret_cast<std::uintptr_t>(found->getUserData()) - 1);
      }
    }
  }
  *distance = best;
}

}  // namespace cukekin::col

// The collision kernels: Pinocchio places the arm's shapes, coal checks them.
#include "collision/checker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include <coal/BVH/BVH_model.h>
#include <coal/broadphase/broadphase_dynamic_AABB_tree.h>
#include <coal/collision.h>
#include <coal/distance.h>
#include <coal/shape/geometric_shapes.h>

#include <Eigen/Eigenvalues>

#include "common/parallel.hpp"
#include "pinocchio/algorithm/joint-configuration.hpp"
#include "pinocchio/algorithm/kinematics.hpp"
#include "pinocchio/model_impl.hpp"
#include "pinocchio/multibody/data.hpp"
#include "pinocchio/multibody/model.hpp"

namespace cukekin::col {

namespace pn = ::pinocchio;
using coal::CollisionObject;
using coal::Transform3s;
using coal::Vec3s;

namespace {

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

// A mesh as coal's BVH of oriented boxes (what pinocchio.buildGeomFromUrdf loads a URDF's
// mesh into), from the next vertices and triangles of `shapes`; `vertex`, `triangle`: where
// they start, advanced past them.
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

// [m] added to the margin of the tests on hulls: GJK's answers are good to ~1e-6 m, and a
// hull test must never call a pair apart that coal's test of the meshes would not.
constexpr double kHullSlack = 1e-5;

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

// A shape between two capsules on one axis (in its own frame): the outer one holds it, the
// inner one lies inside it. Two outer capsules apart by more than the margin prove a pair
// free, two inner ones nearer than it prove a collision, without coal's GJK; only a pair
// in between goes to coal. For a sphere or a capsule both are the shape itself.
struct Bound {
  Vec3s center = Vec3s::Zero();  // of the axis segment, in the shape's frame
  Vec3s axis = Vec3s::UnitZ();   // unit
  double outer_half = 0, outer_radius = 0;
  double inner_half = 0, inner_radius = -1;  // inner_radius < 0: no inner capsule
};

// A bound placed in the base frame: its axis' centre and direction.
struct Segment {
  Vec3s center = Vec3s::Zero();
  Vec3s axis = Vec3s::UnitZ();
};

// A capsule about `vertices` along `axis` (unit): the line through the centre of their
// projections' box on the normal plane, the radius their farthest distance from it, the
// segment as short as that radius allows. A capsule is convex, so holding the vertices it
// holds the triangles between them.
Bound capsule_about(const std::vector<Vec3s>& vertices, const Vec3s& axis) {
  const Vec3s u = axis.unitOrthogonal(), w = axis.cross(u);
  double lo_u = std::numeric_limits<double>::infinity(), hi_u = -lo_u, lo_w = lo_u, hi_w = -lo_u;
  for (const Vec3s& v : vertices) {
    lo_u = std::min(lo_u, u.dot(v));
    hi_u = std::max(hi_u, u.dot(v));
    lo_w = std::min(lo_w, w.dot(v));
    hi_w = std::max(hi_w, w.dot(v));
  }
  const Vec3s base = 0.5 * (lo_u + hi_u) * u + 0.5 * (lo_w + hi_w) * w;
  double radius = 0;
  for (const Vec3s& v : vertices) radius = std::max(radius, (v - base - axis.dot(v) * axis).norm());
  // Vertex v (height t, distance p from the line) lies in the capsule of segment [s0, s1]
  // when s0 - h <= t <= s1 + h, h = sqrt(radius^2 - p^2).
  double s0 = std::numeric_limits<double>::infinity(), s1 = -s0;
  for (const Vec3s& v : vertices) {
    const double t = axis.dot(v), p = (v - base - t * axis).norm();
    const double h = std::sqrt(std::max(0.0, radius * radius - p * p));
    s0 = std::min(s0, t + h);
    s1 = std::max(s1, t - h);
  }
  if (s0 > s1) s0 = s1 = 0.5 * (s0 + s1);  // one ball holds them all
  Bound b;
  b.axis = axis;
  b.center = base + 0.5 * (s0 + s1) * axis;
  b.outer_half = 0.5 * (s1 - s0);
  b.outer_radius = radius * (1 + 1e-12) + 1e-12;  // rounding: never a vertex outside
  return b;
}

// The capsule of least volume about a mesh's vertices along its principal axis or a
// coordinate axis.
Bound mesh_bound(const std::vector<Vec3s>& vertices) {
  Vec3s mean = Vec3s::Zero();
  for (const Vec3s& v : vertices) mean += v;
  mean /= static_cast<double>(vertices.size());
  coal::Matrix3s covariance = coal::Matrix3s::Zero();
  for (const Vec3s& v : vertices) covariance += (v - mean) * (v - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<coal::Matrix3s> eigen(covariance);
  const Vec3s axes[4] = {eigen.eigenvectors().col(2).normalized(), Vec3s::UnitX(), Vec3s::UnitY(),
                         Vec3s::UnitZ()};
  Bound best;
  double best_volume = std::numeric_limits<double>::infinity();
  for (const Vec3s& axis : axes) {
    if (!axis.allFinite()) continue;
    const Bound b = capsule_about(vertices, axis);
    const double r = b.outer_radius;
    const double volume = r * r * (2 * b.outer_half + 4.0 / 3.0 * r);
    if (volume < best_volume) {
      best_volume = volume;
      best = b;
    }
  }
  return best;
}

Bound bound_of(std::int32_t kind, const double* p, const std::vector<Vec3s>* vertices) {
  Bound b;
  switch (kind) {
    case SHAPE_SPHERE:
      b.outer_radius = b.inner_radius = p[0];
      break;
    case SHAPE_CAPSULE:
      b.outer_half = b.inner_half = 0.5 * p[1];
      b.outer_radius = b.inner_radius = p[0];
      break;
    case SHAPE_CYLINDER:  // radius p[0], length p[1] along z
      b.outer_half = 0.5 * p[1];
      b.outer_radius = p[0];
      b.inner_radius = std::min(p[0], 0.5 * p[1]);
      b.inner_half = 0.5 * p[1] - b.inner_radius;
      break;
    case SHAPE_BOX: {  // along its longest side
      int k = 0;
      for (int i = 1; i < 3; ++i)
        if (p[i] > p[k]) k = i;
      const double s1 = p[(k + 1) % 3], s2 = p[(k + 2) % 3];
      b.axis = Vec3s::Unit(k);
      b.outer_half = 0.5 * p[k];
      b.outer_radius = 0.5 * std::hypot(s1, s2);
      b.inner_radius = 0.5 * std::min(s1, s2);
      b.inner_half = 0.5 * p[k] - b.inner_radius;
      break;
    }
    default:  // a mesh: the smallest of a few capsules about its vertices, no inner one
      b = mesh_bound(*vertices);
      break;
  }
  return b;
}

Segment place_bound(const Bound& b, const coal::Matrix3s& rotation, const Vec3s& translation) {
  return Segment{rotation * b.center + translation, rotation * b.axis};
}

// The distance between the segments centre +- half * axis of a and b (half >= 0).
double segment_distance(const Segment& a, double ha, const Segment& b, double hb) {
  const Vec3s w = a.center - b.center;
  const double c = a.axis.dot(b.axis), d = a.axis.dot(w), e = b.axis.dot(w);
  const double den = 1.0 - c * c;
  double s = den > 1e-12 ? (c * e - d) / den : 0.0;
  s = std::clamp(s, -ha, ha);
  double t = std::clamp(e + s * c, -hb, hb);
  s = std::clamp(t * c - d, -ha, ha);
  t = std::clamp(e + s * c, -hb, hb);
  return (w + s * a.axis - t * b.axis).norm();
}

// 1: the pair is within the margin (a collision), 0: apart by more than it, -1: ask coal.
// A slack of 1e-9 m leaves the borderline cases to coal.
// `outer_distance`, when given, receives the outer capsules' distance [m].
int bound_test(const Bound& ba, const Segment& sa, const Bound& bb, const Segment& sb,
               double margin, double* outer_distance = nullptr) {
  constexpr double slack = 1e-9;
  const double outer = segment_distance(sa, ba.outer_half, sb, bb.outer_half) - ba.outer_radius -
                       bb.outer_radius;
  if (outer_distance != nullptr) *outer_distance = outer;
  if (outer > margin + slack) return 0;
  if (ba.inner_radius < 0 || bb.inner_radius < 0) return -1;
  const double inner = segment_distance(sa, ba.inner_half, sb, bb.inner_half) - ba.inner_radius -
                       bb.inner_radius;
  return inner < margin - slack ? 1 : -1;
}

// A pair the bounds left to coal: an arm shape and a scene shape (other >= 0) or another
// arm shape (-1 - other), with the count of meshes in it (the narrow phase's cost class).
struct Candidate {
  std::int32_t arm = -1, other = -1, meshes = 0;
  std::int32_t pair = -1;  // a self pair's index (its margin), -1 for a scene pair
  double outer = 0;  // the outer capsules' distance [m]: the deeper they overlap, the likelier
  bool operator==(const Candidate& c) const { return arm == c.arm && other == c.other; }
};

// The scene shapes near the query shape: stops at the first one that the bounds prove
// within the margin, keeps those they leave undecided as candidates for coal.
struct Bounded : coal::CollisionCallBackBase {
  double margin = 0;
  Candidate query;  // its arm and meshes
  const Bound* query_bound = nullptr;
  const Segment* query_segment = nullptr;
  const std::vector<Bound>* scene_bounds = nullptr;
  const std::vector<Segment>* scene_segments = nullptr;
  std::vector<Candidate>* candidates = nullptr;
  std::size_t skip_lo = 0, skip_hi = 0;  // scene rows [lo, hi) left out (the grasped fruit)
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
    if (known < 0)
      candidates->push_back({query.arm, static_cast<std::int32_t>(k), query.meshes, -1, outer});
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

}  // namespace

struct CheckerImpl {
  pn::Model model;
  std::vector<std::shared_ptr<coal::CollisionGeometry>> arm_shapes;
  std::vector<Transform3s> arm_placements;
  std::vector<pn::JointIndex> arm_joints;
  std::vector<Bound> arm_bounds;
  std::vector<std::int32_t> arm_meshes;  // 1 for a mesh shape, 0 for a primitive
  // A mesh's convex hull (nullptr for a primitive): hulls apart prove the meshes apart for
  // a few GJK steps, where coal's test of the meshes walks their bounding volumes.
  std::vector<std::shared_ptr<coal::CollisionGeometry>> arm_hulls;
  std::vector<std::unique_ptr<CollisionObject>> scene;  // user data: 1 + index
  std::vector<Bound> scene_bounds;
  std::vector<Segment> scene_segments;  // the scene's bounds, placed
  coal::DynamicAABBTreeCollisionManager tree;
  std::vector<std::pair<std::size_t, std::size_t>> pairs;

  // What one thread needs: its Data and the arm's shapes placed at its configuration.
  struct Work {
    pn::Data data;
    std::vector<std::unique_ptr<CollisionObject>> objects;
    std::vector<CollisionObject*> arm;
    std::vector<Segment> segments;  // the arm's bounds, placed
    std::vector<Candidate> candidates;
    Candidate last;  // the pair that collided last on this thread (arm < 0: none)
    explicit Work(const CheckerImpl& c) : data(c.model), segments(c.arm_shapes.size()) {
      for (const auto& shape : c.arm_shapes) {
        // The shapes' local boxes were computed once by the Checker: threads only read them.
        objects.push_back(std::make_unique<CollisionObject>(shape, false));
        arm.push_back(objects.back().get());
      }
    }
  };

  // Works kept between calls (a pinocchio::Data and the arm's objects cost ~50 us to
  // build, more than a configuration's check): taken for a chunk, given back after it.
  mutable std::mutex pool_mutex;
  mutable std::vector<std::unique_ptr<Work>> pool;

  std::unique_ptr<Work> take() const {
    {
      const std::lock_guard<std::mutex> lock(pool_mutex);
      if (!pool.empty()) {
        std::unique_ptr<Work> w = std::move(pool.back());
        pool.pop_back();
        return w;
      }
    }
    return std::make_unique<Work>(*this);
  }

  void give(std::unique_ptr<Work> w) const {
    const std::lock_guard<std::mutex> lock(pool_mutex);
    pool.push_back(std::move(w));
  }

  void place(Work& w, const double* q) const {
    const Eigen::Map<const Eigen::VectorXd> values(q, model.nq);
    pn::forwardKinematics(model, w.data, values);
    for (std::size_t g = 0; g < arm_shapes.size(); ++g) {
      const pn::SE3& joint = w.data.oMi[arm_joints[g]];
      const Transform3s& local = arm_placements[g];
      const Transform3s world(joint.rotation() * local.getRotation(),
                              joint.rotation() * local.getTranslation() + joint.translation());
      w.arm[g]->setTransform(world);
      w.arm[g]->computeAABB();
      w.segments[g] = place_bound(arm_bounds[g], world.getRotation(), world.getTranslation());
    }
  }

  // Whether coal finds the pair within the request's margin. With a mesh in it, the
  // hulls first: they hold the meshes, so hulls apart by more than the margin (and a
  // slack over GJK's tolerance) are a proof; only hulls that meet leave it to the meshes.
  bool narrow(Work& w, const Candidate& c, const coal::CollisionRequest& request) const {
    const CollisionObject* a = w.arm[c.arm];
    const CollisionObject* b =
        c.other >= 0 ? scene[static_cast<std::size_t>(c.other)].get() : w.arm[-1 - c.other];
    const coal::CollisionGeometry* hull_a = arm_hulls[c.arm].get();
    const coal::CollisionGeometry* hull_b =
        c.other >= 0 ? nullptr : arm_hulls[static_cast<std::size_t>(-1 - c.other)].get();
    if (hull_a != nullptr || hull_b != nullptr) {
      coal::CollisionRequest loose = request;
      loose.security_margin += kHullSlack;
      coal::CollisionResult result;
      coal::collide(hull_a != nullptr ? hull_a : a->collisionGeometryPtr(), a->getTransform(),
                    hull_b != nullptr ? hull_b : b->collisionGeometryPtr(), b->getTransform(),
                    loose, result);
      if (!result.isCollision()) return false;
    }
    coal::CollisionResult result;
    coal::collide(a, b, request, result);
    return result.isCollision();
  }

  // The bound test of a candidate pair (1: within the margin, 0: apart, -1: ask coal).
  int bounded(const Work& w, const Candidate& c, double margin) const {
    const auto a = static_cast<std::size_t>(c.arm);
    if (c.other >= 0) {
      const auto k = static_cast<std::size_t>(c.other);
      return bound_test(arm_bounds[a], w.segments[a], scene_bounds[k], scene_segments[k], margin);
    }
    const auto b = static_cast<std::size_t>(-1 - c.other);
    return bound_test(arm_bounds[a], w.segments[a], arm_bounds[b], w.segments[b], margin);
  }

  // The bounds decide most pairs; coal checks the rest, after the pair that collided last
  // on this thread (neighbouring configurations of a path, and the poses a planner samples,
  // often share it). Each pair's answer is exact, so the order changes the time only.
  // `extra` (nullptr: none): this row's margins [m] added to `margin`, one per arm shape
  // (its scene pairs) then one per self pair. `skip` (nullptr: none): this row's scene rows
  // [skip[0], skip[1]) left out (what the gripper may touch).
  bool free_one(Work& w, const double* q, double margin, bool self, const double* extra,
                const std::int32_t* skip = nullptr) const {
    if (!all_finite(q)) return false;
    const std::size_t skip_lo = skip == nullptr ? 0 : static_cast<std::size_t>(skip[0]);
    const std::size_t skip_hi = skip == nullptr ? 0 : static_cast<std::size_t>(skip[1]);
    const auto skipped = [&](const Candidate& c) {
      return c.other >= 0 && static_cast<std::size_t>(c.other) >= skip_lo &&
             static_cast<std::size_t>(c.other) < skip_hi;
    };
    place(w, q);
    const std::size_t shapes = arm_shapes.size();
    const auto margin_of = [&](const Candidate& c) {
      if (extra == nullptr) return margin;
      return margin + (c.pair >= 0 ? extra[shapes + static_cast<std::size_t>(c.pair)]
                                   : extra[static_cast<std::size_t>(c.arm)]);
    };
    coal::CollisionRequest request;  // coal's own GJK tolerance: a yes/no answer
    Candidate tried;
    if (w.last.arm >= 0 && (self || w.last.other >= 0) && !skipped(w.last)) {
      const double m = margin_of(w.last);
      const int known = bounded(w, w.last, m);
      if (known == 1) return false;
      if (known < 0) {
        request.security_margin = m;
        if (narrow(w, w.last, request)) return false;
        tried = w.last;
      }
    }
    w.candidates.clear();
    if (!scene.empty()) {
      Bounded hit;
      hit.scene_bounds = &scene_bounds;
      hit.scene_segments = &scene_segments;
      hit.candidates = &w.candidates;
      hit.skip_lo = skip_lo;
      hit.skip_hi = skip_hi;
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
        const Vec3s grow = Vec3s::Constant(std::max(0.0, m));
        coal::AABB box = w.arm[a]->getAABB();
        box.min_ -= grow;
        box.max_ += grow;
        if (!box.overlap(w.arm[b]->getAABB())) continue;
        double outer = 0;
        const int known =
            bound_test(arm_bounds[a], w.segments[a], arm_bounds[b], w.segments[b], m, &outer);
        if (known == 1) return false;
        if (known < 0)
          w.candidates.push_back({static_cast<std::int32_t>(a), -1 - static_cast<std::int32_t>(b),
                                  arm_meshes[a] + arm_meshes[b], static_cast<std::int32_t>(p),
                                  outer});
      }
    }
    // Pairs without a mesh first (cheap), then those with one, then two; in each class the
    // deepest overlap of the outer capsules first: a folded arm's links overlap deeply,
    // while a near miss (a wrist beside the gripper) costs coal the most and rarely collides.
    const auto first_mesh = std::stable_partition(w.candidates.begin(), w.candidates.end(),
                                                  [](const Candidate& c) { return c.meshes == 0; });
    std::sort(first_mesh, w.candidates.end(), [](const Candidate& a, const Candidate& b) {
      return a.meshes != b.meshes ? a.meshes < b.meshes : a.outer < b.outer;
    });
    for (const Candidate& c : w.candidates) {
      if (c == tried) continue;
      request.security_margin = margin_of(c);
      if (narrow(w, c, request)) {
        w.last = c;
        return false;
      }
    }
    return true;
  }

  void clearance_one(Work& w, const double* q, bool self, double* distance, std::int32_t* arm,
                     std::int32_t* other) const {
    *distance = std::numeric_limits<double>::quiet_NaN();
    *arm = -1;
    *other = -1;
    if (!all_finite(q)) return;
    place(w, q);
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

  bool all_finite(const double* q) const {
    bool finite = true;
    for (int i = 0; i < model.nq; ++i) finite &= std::isfinite(q[i]);
    return finite;
  }
};

namespace {

// What a tree build on its own thread shares with the constructor that waits for it.
struct TreeBuild {
  std::mutex mutex;
  bool done = false;
  std::unique_ptr<CheckerImpl> abandoned;  // the impl, when the constructor gave up waiting
};

// coal's tree build (a big share of a big cloud's) cannot be polled: it runs on a thread of
// its own while the constructor polls `cancel`. Stopped, the constructor leaves the impl to
// that thread, which frees it once its build is done, and throws Cancelled.
void build_tree(std::unique_ptr<CheckerImpl>& impl, std::vector<CollisionObject*> objects,
                Cancel* cancel) {
  CheckerImpl* c = impl.get();
  if (cancel == nullptr) {
    c->tree.registerObjects(objects);
    c->tree.setup();
    return;
  }
  auto state = std::make_shared<TreeBuild>();
  std::thread builder;
  try {
    builder = std::thread([c, state, objects = std::move(objects)]() mutable {
      c->tree.registerObjects(objects);
      c->tree.setup();
      std::lock_guard<std::mutex> lock(state->mutex);
      state->done = true;
      state->abandoned.reset();  // freed here when the constructor gave up
    });
  } catch (const std::system_error&) {  // no thread to be had: build here, unpolled
    c->tree.registerObjects(objects);
    c->tree.setup();
    return;
  }
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(state->mutex);
      if (state->done) break;
    }
    if (cancel_requested(cancel)) {
      {
        std::lock_guard<std::mutex> lock(state->mutex);
        if (!state->done) state->abandoned = std::move(impl);
      }
      builder.detach();
      throw Cancelled{};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  builder.join();
}

}  // namespace

Checker::Checker(const pin::Robot& robot, const Shapes& arm, const Shapes& scene,
                 const std::int32_t* pairs, std::size_t pair_count, Cancel* cancel)
    : impl_(std::make_unique<CheckerImpl>()) {
  CheckerImpl& c = *impl_;
  c.model = robot.impl().model;  // checked for consistency when the Robot was made
  std::size_t vertex = 0, triangle = 0;
  for (std::size_t g = 0; g < arm.n; ++g) {
    if (cancel_requested(cancel)) throw Cancelled{};
    if (arm.joints[g] < 0 || static_cast<std::size_t>(arm.joints[g]) >= c.model.joints.size())
      throw std::invalid_argument("arm shape joint index out of range");
    if (arm.kinds[g] == SHAPE_MESH) {
      const std::size_t first = vertex;
      c.arm_shapes.push_back(make_mesh(arm, arm.params + 3 * g, vertex, triangle));
      std::vector<Vec3s> points;
      for (std::size_t k = first; k < vertex; ++k)
        points.emplace_back(arm.vertices[3 * k], arm.vertices[3 * k + 1], arm.vertices[3 * k + 2]);
      c.arm_bounds.push_back(bound_of(SHAPE_MESH, arm.params + 3 * g, &points));
    } else {
      c.arm_shapes.push_back(make_shape(arm.kinds[g], arm.params + 3 * g));
      c.arm_bounds.push_back(bound_of(arm.kinds[g], arm.params + 3 * g, nullptr));
    }
    c.arm_meshes.push_back(arm.kinds[g] == SHAPE_MESH ? 1 : 0);
    c.arm_hulls.push_back(arm.kinds[g] == SHAPE_MESH ? hull_of(*c.arm_shapes.back()) : nullptr);
    c.arm_shapes.back()->computeLocalAABB();
    c.arm_placements.push_back(placement(arm.placements + 12 * g));
    c.arm_joints.push_back(static_cast<pn::JointIndex>(arm.joints[g]));
  }
  std::vector<CollisionObject*> objects;
  objects.reserve(scene.n);
  // Identical shapes (the balls of a point cloud) share one geometry.
  std::shared_ptr<coal::CollisionGeometry> last;
  double last_params[3] = {0, 0, 0};
  std::int32_t last_kind = -1;
  for (std::size_t k = 0; k < scene.n; ++k) {
    if (k % 1024 == 0 && cancel_requested(cancel)) throw Cancelled{};
    const double* p = scene.params + 3 * k;
    const std::vector<Vec3s>* points = nullptr;
    if (scene.kinds[k] == SHAPE_MESH) {  // the next vertices and triangles after the arm's
      last = make_mesh(scene, p, vertex, triangle);
      last_kind = -1;  // meshes of the same sizes differ: none is shared
      points = static_cast<const coal::BVHModelBase&>(*last).vertices.get();
    } else if (!(last && last_kind == scene.kinds[k] && std::equal(p, p + 3, last_params))) {
      last = make_shape(scene.kinds[k], p);
      last_kind = scene.kinds[k];
      std::copy(p, p + 3, last_params);
    }
    const Transform3s where = placement(scene.placements + 12 * k);
    c.scene_bounds.push_back(bound_of(scene.kinds[k], p, points));
    c.scene_segments.push_back(
        place_bound(c.scene_bounds.back(), where.getRotation(), where.getTranslation()));
    auto object = std::make_unique<CollisionObject>(last, where);
    object->computeAABB();
    object->setUserData(reinterpret_cast<void*>(static_cast<std::uintptr_t>(k + 1)));
    objects.push_back(object.get());
    c.scene.push_back(std::move(object));
  }
  if (cancel_requested(cancel)) throw Cancelled{};
  if (!objects.empty()) build_tree(impl_, std::move(objects), cancel);
  for (std::size_t k = 0; k < pair_count; ++k) {
    const std::int32_t a = pairs[2 * k], b = pairs[2 * k + 1];
    if (a < 0 || b < 0 || static_cast<std::size_t>(a) >= arm.n ||
        static_cast<std::size_t>(b) >= arm.n || a == b)
      throw std::invalid_argument("self pair index out of range");
    c.pairs.emplace_back(static_cast<std::size_t>(a), static_cast<std::size_t>(b));
  }
}

Checker::~Checker() = default;
Checker::Checker(Checker&&) noexcept = default;

int Checker::nq() const { return impl_->model.nq; }
std::size_t Checker::arm_count() const { return impl_->arm_shapes.size(); }
std::size_t Checker::scene_count() const { return impl_->scene.size(); }
std::size_t Checker::pair_count() const { return impl_->pairs.size(); }

// A row costs from ~1 us to ~1 ms (meshes near each other): the rows ask `cancel` one by
// one, so that a chunk of slow rows stops within the poll interval too.
void Checker::free(const double* q, std::size_t n, double margin, bool self, std::uint8_t* out,
                   Cancel* cancel, const double* extra, const std::int32_t* skip) const {
  const CheckerImpl& c = *impl_;
  const auto nq = static_cast<std::size_t>(c.model.nq);
  const std::size_t width = c.arm_shapes.size() + c.pairs.size();
  parallel_for(
      n, 128,  // ~3 us a row: threads pay from ~100 rows
      [&](std::size_t lo, std::size_t hi) {
        std::unique_ptr<CheckerImpl::Work> work = c.take();
        for (std::size_t i = lo; i < hi && !cancel_requested(cancel); ++i)
          out[i] = c.free_one(*work, q + i * nq, margin, self,
                              extra == nullptr ? nullptr : extra + i * width,
                              skip == nullptr ? nullptr : skip + 2 * i);
        c.give(std::move(work));
      },
      cancel);
}

bool Checker::free_one(const double* q, double margin, bool self, const double* extra) const {
  const CheckerImpl& c = *impl_;
  std::unique_ptr<CheckerImpl::Work> work = c.take();
  const bool free = c.free_one(*work, q, margin, self, extra);
  c.give(std::move(work));
  return free;
}

void Checker::clearance(const double* q, std::size_t n, bool self, double* distance,
                        std::int32_t* arm, std::int32_t* other, Cancel* cancel) const {
  const CheckerImpl& c = *impl_;
  const auto nq = static_cast<std::size_t>(c.model.nq);
  parallel_for(
      n, 16,  // ~30 us a row
      [&](std::size_t lo, std::size_t hi) {
        std::unique_ptr<CheckerImpl::Work> work = c.take();
        for (std::size_t i = lo; i < hi && !cancel_requested(cancel); ++i)
          c.clearance_one(*work, q + i * nq, self, distance + i, arm + i, other + i);
        c.give(std::move(work));
      },
      cancel);
}

}  // namespace cukekin::col

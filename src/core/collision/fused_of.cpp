// The fused kernel's tables (fused.hpp) read off the Checker: the model's joints, the arm's
// shapes and balls, the scene's shapes, the self pairs. Unusable (the exact path only) when
// a joint is of a type the fused FK does not cover (free-flyer, spherical, planar, helical,
// universal, translation, ellipsoid, composite, or a mimic of one of these).
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include <coal/collision.h>
#include <coal/distance.h>

#include "collision/checker_impl.hpp"
#include "collision/fused.hpp"
#include "pinocchio/multibody/model.hpp"

namespace cukekin::col {

namespace {

namespace pn = ::pinocchio;
using JC = pn::JointCollectionDefault;

template <class Joint>
const Joint* as(const pn::JointModel& joint) {
  return boost::get<Joint>(&joint.toVariant());
}

bool set(FusedJoint& j, FusedMotion motion, const Eigen::Vector3d& axis) {
  j.motion = motion;
  for (int k = 0; k < 3; ++k) j.axis[k] = axis[k];
  for (int k = 0; k < 3; ++k)
    if (axis[k] == 1 && axis[(k + 1) % 3] == 0 && axis[(k + 2) % 3] == 0)
      j.unit = static_cast<std::int8_t>(k);
  return true;
}

template <class Model>
bool motion_of(const Model& joint, FusedJoint& j) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                        z = Eigen::Vector3d::UnitZ();
  using M = FusedMotion;
  if (as<JC::JointModelRX>(joint)) return set(j, M::kRevolute, x);
  if (as<JC::JointModelRY>(joint)) return set(j, M::kRevolute, y);
  if (as<JC::JointModelRZ>(joint)) return set(j, M::kRevolute, z);
  if (const auto* r = as<JC::JointModelRevoluteUnaligned>(joint))
    return set(j, M::kRevolute, r->axis);
  if (as<JC::JointModelRUBX>(joint)) return set(j, M::kUnbounded, x);
  if (as<JC::JointModelRUBY>(joint)) return set(j, M::kUnbounded, y);
  if (as<JC::JointModelRUBZ>(joint)) return set(j, M::kUnbounded, z);
  if (const auto* u = as<JC::JointModelRevoluteUnboundedUnaligned>(joint))
    return set(j, M::kUnbounded, u->axis);
  if (as<JC::JointModelPX>(joint)) return set(j, M::kPrismatic, x);
  if (as<JC::JointModelPY>(joint)) return set(j, M::kPrismatic, y);
  if (as<JC::JointModelPZ>(joint)) return set(j, M::kPrismatic, z);
  if (const auto* p = as<JC::JointModelPrismaticUnaligned>(joint))
    return set(j, M::kPrismatic, p->axis);
  return false;
}

void copy_rigid(const coal::Matrix3s& r, const Vec3s& p, double* out_r, double* out_p) {
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) out_r[3 * i + k] = r(i, k);
    out_p[i] = p[i];
  }
}

// Rounded up as spheres.cpp rounds its radii: placing the ball never leaves a point out.
double up(double r) { return r * (1 + 1e-12) + 1e-12; }
// And an inner ball's radius rounded down (it stays inside its solid).
double down(double r) { return std::max(r * (1 - 1e-12) - 1e-12, 0.0); }

// A ball (x, y, z, radius) of shape s's frame appended to `out` in its joint's frame.
void push_in_joint(const FusedShape& s, const Vec3s& c, double radius, bool inner,
                   std::vector<double>& out) {
  double x[3];
  for (int i = 0; i < 3; ++i)
    x[i] = s.r[3 * i] * c[0] + s.r[3 * i + 1] * c[1] + s.r[3 * i + 2] * c[2] + s.p[i];
  out.insert(out.end(), {x[0], x[1], x[2], inner ? down(radius) : up(radius)});
}

double norm3(const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

constexpr double kNoBound = -std::numeric_limits<double>::infinity();
constexpr double kReachSlack = 1e-9;  // [m] far above the sums' rounding

// [m] the farthest point c of joint j's frame can lie from the origin of joint `from` (j
// or a joint before it; that origin in from's parent's frame, fixed there) over every
// configuration: each revolute joint turns about its own origin, so the distance grows by
// at most each joint's offset from its parent. +inf where a joint on the way (`from`
// included) is prismatic or unbounded (a translation, or (cos, sin) not of unit norm).
double reach(const Fused& f, std::size_t from, std::size_t j, const double* c) {
  double r = norm3(c);
  for (;; j = f.joints[j].parent) {
    if (j == 0 || f.joints[j].motion != FusedMotion::kRevolute)
      return std::numeric_limits<double>::infinity();
    if (j == from) return up(r);
    r += norm3(f.joints[j].p);
  }
}

// The joints from j to the universe (j first, 0 last).
std::vector<std::size_t> chain(const Fused& f, std::size_t j) {
  std::vector<std::size_t> out{j};
  while (j != 0) out.push_back(j = f.joints[j].parent);
  return out;
}

// A ball holding shape g's bounding ball over every configuration, in the frame of joint
// m, a joint of its chain: its centre (3) and radius (+inf: unbounded).
void reach_ball(const Fused& f, std::size_t g, std::size_t m, double* c, double& radius) {
  const FusedShape& s = f.shapes[g];
  const std::vector<std::size_t> joints = chain(f, s.joint);
  if (s.joint == m) {
    std::copy(s.center, s.center + 3, c);
    radius = s.radius;
    return;
  }
  std::size_t child = s.joint;  // the joint after m on the way to the shape
  for (std::size_t k = 0; k + 1 < joints.size(); ++k)
    if (joints[k + 1] == m) child = joints[k];
  std::copy(f.joints[child].p, f.joints[child].p + 3, c);
  radius = reach(f, child, s.joint, s.center) + s.radius;
}

// The bounds of Fused::reach_gap, scene_order and pair_reach_gap.
void reach_gaps(Fused& f) {
  const std::size_t n = f.scene.size();
  f.scene_order.resize(f.shapes.size() * n);
  f.reach_gap.assign(f.shapes.size() * n, kNoBound);
  f.scene_box.assign(f.shapes.size() * 6 * n, 0.0);
  for (std::size_t g = 0; g < f.shapes.size(); ++g) {
    std::vector<std::pair<double, std::uint32_t>> order;
    double c[3], radius = 0;
    reach_ball(f, g, 0, c, radius);
    for (std::size_t k = 0; k < n; ++k) {
      const FusedObstacle& o = f.scene[k];
      double d2 = 0;  // the ball's centre to the obstacle's box
      for (int i = 0; i < 3; ++i) {
        const double e = std::max(std::max(o.lo[i] - c[i], c[i] - o.hi[i]), 0.0);
        d2 += e * e;
      }
      const double gap = std::sqrt(d2) - radius - kReachSlack;
      order.emplace_back(f.shapes[g].fixed || !(gap == gap) ? kNoBound : gap,
                         static_cast<std::uint32_t>(k));
    }
    std::stable_sort(order.begin(), order.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t k = 0; k < n; ++k) {
      f.reach_gap[g * n + k] = order[k].first;
      f.scene_order[g * n + k] = order[k].second;
      const FusedObstacle& o = f.scene[order[k].second];
      for (std::size_t a = 0; a < 3; ++a) {
        f.scene_box[(g * 6 + a) * n + k] = o.lo[a];
        f.scene_box[(g * 6 + 3 + a) * n + k] = o.hi[a];
      }
    }
  }
  f.pair_reach_gap.assign(f.pair_a.size(), kNoBound);
  for (std::size_t p = 0; p < f.pair_a.size(); ++p) {
    const std::vector<std::size_t> a = chain(f, f.shapes[f.pair_a[p]].joint);
    const std::vector<std::size_t> b = chain(f, f.shapes[f.pair_b[p]].joint);
    std::size_t m = 0;  // the deepest joint of both chains
    for (std::size_t j : a)
      if (std::find(b.begin(), b.end(), j) != b.end()) {
        m = j;
        break;
      }
    double ca[3], cb[3], ra = 0, rb = 0;
    reach_ball(f, f.pair_a[p], m, ca, ra);
    reach_ball(f, f.pair_b[p], m, cb, rb);
    const double v[3] = {ca[0] - cb[0], ca[1] - cb[1], ca[2] - cb[2]};
    const double gap = norm3(v) - ra - rb - kReachSlack;
    f.pair_reach_gap[p] = gap == gap ? gap : kNoBound;
  }
}

// Fused::run_end, run_joint and run_ball: runs of two pairs or more.
void pair_runs(Fused& f) {
  const std::size_t n = f.pair_a.size();
  f.run_end.resize(n);
  f.run_joint.assign(n, 0);
  f.run_ball.assign(4 * n, 0.0);
  for (std::size_t p = 0; p < n;) {
    const std::size_t joint = f.shapes[f.pair_b[p]].joint;
    std::size_t end = p + 1;
    while (end < n && f.pair_a[end] == f.pair_a[p] && f.shapes[f.pair_b[end]].joint == joint)
      ++end;
    f.run_end[p] = end;
    for (std::size_t q = p + 1; q < end; ++q) f.run_end[q] = q + 1;
    if (end > p + 1) {
      double c[3] = {0, 0, 0};
      for (std::size_t q = p; q < end; ++q)
        for (int k = 0; k < 3; ++k) c[k] += f.shapes[f.pair_b[q]].center[k];
      for (double& v : c) v /= static_cast<double>(end - p);
      double radius = 0;
      for (std::size_t q = p; q < end; ++q) {
        const FusedShape& s = f.shapes[f.pair_b[q]];
        const double v[3] = {s.center[0] - c[0], s.center[1] - c[1], s.center[2] - c[2]};
        radius = std::max(radius, norm3(v) + s.radius);
      }
      f.run_joint[p] = joint;
      f.run_ball[4 * p] = c[0];
      f.run_ball[4 * p + 1] = c[1];
      f.run_ball[4 * p + 2] = c[2];
      // Rounded up over the sums' and the placement's rounding (as the bounding balls'),
      // NaN or inf: no run.
      f.run_ball[4 * p + 3] = up(up(radius));
      if (!std::isfinite(f.run_ball[4 * p + 3])) f.run_end[p] = p + 1;
    }
    p = end;
  }
}

}  // namespace

Fused fused_of(const CheckerImpl& c) {
  Fused f;
  const pn::Model& model = c.model;
  f.nq = static_cast<std::size_t>(model.nq);
  f.joints.resize(model.joints.size());
  for (std::size_t j = 1; j < model.joints.size(); ++j) {
    FusedJoint& fj = f.joints[j];
    const pn::JointModel& joint = model.joints[j];
    fj.parent = model.parents[j];
    fj.iq = static_cast<std::size_t>(joint.idx_q());
    if (const auto* mimic = as<JC::JointModelMimic>(joint)) {
      // A mimic of a revolute or prismatic joint: its angle is scaling * q + offset.
      const pn::JointModel inner(mimic->jmodel());
      if (!motion_of(inner, fj) || fj.motion == FusedMotion::kUnbounded) return Fused{};
      fj.scaling = mimic->scaling();
      fj.offset = mimic->offset();
    } else if (!motion_of(joint, fj)) {
      return Fused{};
    }
    const std::size_t need = fj.iq + (fj.motion == FusedMotion::kUnbounded ? 2 : 1);
    if (fj.parent >= j || need > f.nq) return Fused{};
    const pn::SE3& m = model.jointPlacements[j];
    copy_rigid(m.rotation(), m.translation(), fj.r, fj.p);
  }
  for (std::size_t g = 0; g < c.arm_shapes.size(); ++g) {
    FusedShape s;
    s.joint = c.arm_joints[g];
    s.fixed = s.joint == 0;
    if (g >= c.arm_solids.size()) return Fused{};
    s.kind = c.arm_solids[g].kind;
    std::copy(c.arm_solids[g].p, c.arm_solids[g].p + 3, s.size);
    copy_rigid(c.arm_placements[g].getRotation(), c.arm_placements[g].getTranslation(), s.r, s.p);
    const SphereModel& m = c.arm_spheres[g];
    if (m.coarse.empty() || m.first.size() != m.coarse.size() + 1) return Fused{};
    // Every ball moved to the joint's frame (the kernel places them by the joint alone),
    // outer radii rounded up and inner ones down over the move's rounding.
    s.coarse_first = f.coarse.size() / 4;
    Vec3s center = Vec3s::Zero();
    for (const Ball& b : m.coarse) center += b.center;
    center /= static_cast<double>(m.coarse.size());
    double radius = 0;
    for (const Ball& b : m.coarse) {
      radius = std::max(radius, (b.center - center).norm() + b.radius);
      push_in_joint(s, b.center, b.radius, false, f.coarse);
    }
    s.coarse_end = f.coarse.size() / 4;
    s.radius = up(up(radius));
    const std::size_t base = f.fine.size() / 4;
    for (std::size_t i = 0; i < m.coarse.size(); ++i) f.fine_first.push_back(base + m.first[i]);
    for (const Ball& b : m.fine) push_in_joint(s, b.center, b.radius, false, f.fine);
    if (m.leaf_first.size() != m.fine.size() + 1 || m.leaf_first.back() != m.leaf.size())
      return Fused{};
    {  // the leaf level, as the fine one
      const std::size_t leaves = f.leaf.size() / 4;
      for (std::size_t j = 0; j < m.fine.size(); ++j) f.leaf_first.push_back(leaves + m.leaf_first[j]);
      for (const Ball& b : m.leaf) push_in_joint(s, b.center, b.radius, false, f.leaf);
      for (std::size_t j = 0; j < m.fine.size(); ++j) {
        f.twig_first.push_back(f.twig.size() / 4);
        for (std::size_t a = leaves + m.leaf_first[j]; a < leaves + m.leaf_first[j + 1];
             a += kTwigLeaves) {
          const std::size_t e = std::min<std::size_t>(a + kTwigLeaves, leaves + m.leaf_first[j + 1]);
          double c[3] = {0, 0, 0};
          for (std::size_t k = a; k < e; ++k)
            for (int i = 0; i < 3; ++i) c[i] += f.leaf[4 * k + i];
          for (double& v : c) v /= static_cast<double>(e - a);
          double radius = 0;
          for (std::size_t k = a; k < e; ++k) {
            const double v[3] = {f.leaf[4 * k] - c[0], f.leaf[4 * k + 1] - c[1],
                                 f.leaf[4 * k + 2] - c[2]};
            const double r = norm3(v) + f.leaf[4 * k + 3];
            if (r > radius || r != r) radius = r;  // a NaN stays (near everything)
          }
          // Rounded up over the sums' rounding (as the bounding balls').
          f.twig.insert(f.twig.end(), {c[0], c[1], c[2], up(up(radius))});
          f.twig_leaf.push_back(a);
        }
      }
      const bool witnessed = m.witness_first.size() == m.leaf.size() + 1;
      if (!witnessed && !m.witness_first.empty()) return Fused{};
      const std::size_t base = f.witness.size() / 3;
      for (std::size_t k = 0; k < m.leaf.size(); ++k)
        f.witness_first.push_back(base + (witnessed ? m.witness_first[k] : 0));
      for (const Vec3s& v : m.leaf_witness) {
        std::vector<double> placed;
        push_in_joint(s, v, 0, false, placed);
        f.witness.insert(f.witness.end(), placed.begin(), placed.begin() + 3);
      }
    }
    if (g < c.arm_inner.size()) {
      s.inner_first = f.inner.size() / 4;
      double reach = 0;
      for (const Ball& b : c.arm_inner[g]) {
        reach = std::max(reach, (b.center - center).norm() + b.radius);
        push_in_joint(s, b.center, b.radius, true, f.inner);
      }
      s.inner_end = f.inner.size() / 4;
      s.inner_reach = up(up(reach)) + 1e-9;
    }
    {
      std::vector<double> placed;
      push_in_joint(s, center, 0, false, placed);
      std::copy(placed.begin(), placed.begin() + 3, s.center);
    }
    for (int k = 0; k < 3; ++k) {
      s.box_lo[k] = c.box_center[g][k] - c.box_half[g][k];
      s.box_hi[k] = c.box_center[g][k] + c.box_half[g][k];
    }
    f.shapes.push_back(s);
  }
  f.fine_first.push_back(f.fine.size() / 4);
  f.leaf_first.push_back(f.leaf.size() / 4);
  f.twig_first.push_back(f.twig.size() / 4);
  f.twig_leaf.push_back(f.leaf.size() / 4);
  f.witness_first.push_back(f.witness.size() / 3);
  for (const SceneShape& s : c.scene_shapes) {
    FusedObstacle o;
    o.kind = s.kind;
    const coal::Matrix3s rt = s.rotation.transpose();
    copy_rigid(rt, s.translation, o.rt, o.t);
    std::copy(s.p, s.p + 3, o.p);
    for (int k = 0; k < 3; ++k) {
      o.center[k] = s.segment.center[k];
      o.axis[k] = s.segment.axis[k];
      o.lo[k] = s.lo[k];
      o.hi[k] = s.hi[k];
    }
    o.half = s.bound.outer_half;
    o.radius = s.bound.outer_radius;
    f.scene.push_back(o);
  }
  f.fixed_gap.assign(f.shapes.size() * f.scene.size(), -std::numeric_limits<double>::infinity());
  f.fixed_distance.assign(f.fixed_gap.size(), std::numeric_limits<double>::infinity());
  coal::DistanceRequest request;
  request.gjk_tolerance = kGJKTolerance;
  for (std::size_t g = 0; g < f.shapes.size(); ++g) {
    if (!f.shapes[g].fixed) continue;
    for (std::size_t k = 0; k < c.scene.size(); ++k) {
      coal::DistanceResult result;
      coal::distance(c.arm_shapes[g].get(), c.arm_placements[g], c.scene[k]->collisionGeometryPtr(),
                     c.scene[k]->getTransform(), request, result);
      const double d = result.min_distance - kFixedSlack;
      if (!std::isfinite(d)) continue;
      f.fixed_gap[g * c.scene.size() + k] = d;
      // A proof of a collision only where coal's collision test (the exact path's) agrees
      // at a margin below every one the kernel calls a hit at: GJK at kGJKTolerance can
      // stop far below the true distance (a capsule 1e5 m long at 0.8 m: 0), and a hit
      // from that would call a free row colliding.
      // (Coal takes no negative margin with a mesh: 0 there, below every margin it takes.)
      const coal::CollisionGeometry* other = c.scene[k]->collisionGeometryPtr();
      const bool mesh = c.arm_meshes[g] != 0 || other->getObjectType() == coal::OT_BVH;
      coal::CollisionRequest confirm;
      confirm.security_margin = result.min_distance + 0.5 * kInnerDepth;
      if (mesh) confirm.security_margin = std::max(confirm.security_margin, 0.0);
      coal::CollisionResult hit;
      try {
        coal::collide(c.arm_shapes[g].get(), c.arm_placements[g], other,
                      c.scene[k]->getTransform(), confirm, hit);
      } catch (const std::exception&) {
        continue;  // no confirmation: no hit
      }
      if (hit.isCollision()) f.fixed_distance[g * c.scene.size() + k] = result.min_distance;
    }
  }
  for (const auto& [a, b] : c.pairs) {
    f.pair_a.push_back(a);
    f.pair_b.push_back(b);
  }
  pair_runs(f);
  reach_gaps(f);
  f.usable = true;
  return f;
}

}  // namespace cukekin::col

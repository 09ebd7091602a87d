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
    s.coarse_first = f.coarse.size() / 4;
    Vec3s center = Vec3s::Zero();
    for (const Ball& b : m.coarse) center += b.center;
    center /= static_cast<double>(m.coarse.size());
    double radius = 0;
    for (const Ball& b : m.coarse) {
      radius = std::max(radius, (b.center - center).norm() + b.radius);
      f.coarse.insert(f.coarse.end(), {b.center[0], b.center[1], b.center[2], b.radius});
    }
    s.coarse_end = f.coarse.size() / 4;
    for (int k = 0; k < 3; ++k) s.center[k] = center[k];
    s.radius = up(radius);
    const std::size_t base = f.fine.size() / 4;
    for (std::size_t i = 0; i < m.coarse.size(); ++i) f.fine_first.push_back(base + m.first[i]);
    for (const Ball& b : m.fine)
      f.fine.insert(f.fine.end(), {b.center[0], b.center[1], b.center[2], b.radius});
    if (g < c.arm_inner.size()) {
      s.inner_first = f.inner.size() / 4;
      double reach = 0;
      for (const Ball& b : c.arm_inner[g]) {
        reach = std::max(reach, (b.center - center).norm() + b.radius);
        f.inner.insert(f.inner.end(), {b.center[0], b.center[1], b.center[2], b.radius});
      }
      s.inner_end = f.inner.size() / 4;
      s.inner_reach = up(reach) + 1e-9;
    }
    for (int k = 0; k < 3; ++k) {
      s.box_lo[k] = c.box_center[g][k] - c.box_half[g][k];
      s.box_hi[k] = c.box_center[g][k] + c.box_half[g][k];
    }
    f.shapes.push_back(s);
  }
  f.fine_first.push_back(f.fine.size() / 4);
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
  f.usable = true;
  return f;
}

}  // namespace cukekin::col

// The chain of chain.hpp read off a Pinocchio model: the joints that carry one frame,
// with their placements, motions and indices; nullptr where a joint is of a type the
// chain kernels do not cover (free-flyer, spherical, planar, helical, universal,
// translation, ellipsoid, composite, mimic), whose frames keep Pinocchio's own path.
#include <memory>

#include "pinocchio/chain.hpp"
#include "pinocchio/model_impl.hpp"

namespace cukekin::pin {
namespace {

using JC = pn::JointCollectionDefault;

Rigid rigid_of(const pn::SE3& m) {
  Rigid t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      t.r[3 * r + c] = m.rotation()(r, c);
      t.rotates |= t.r[3 * r + c] != (r == c ? 1.0 : 0.0);
    }
    t.p[r] = m.translation()[r];
    t.moves |= t.p[r] != 0.0;
  }
  return t;
}

template <class Joint>
const Joint* as(const pn::JointModel& joint) {
  return boost::get<Joint>(&joint.toVariant());
}

bool set(ChainJoint& j, Motion motion, const Eigen::Vector3d& axis) {
  j.motion = motion;
  for (int k = 0; k < 3; ++k) j.axis[k] = axis[k];
  return true;
}

// The motion (and axis) of a joint; false for the types the chain does not cover.
bool motion_of(const pn::JointModel& joint, ChainJoint& j) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                        z = Eigen::Vector3d::UnitZ();
  if (as<JC::JointModelRX>(joint)) return set(j, Motion::kRevoluteX, x);
  if (as<JC::JointModelRY>(joint)) return set(j, Motion::kRevoluteY, y);
  if (as<JC::JointModelRZ>(joint)) return set(j, Motion::kRevoluteZ, z);
  if (const auto* r = as<JC::JointModelRevoluteUnaligned>(joint))
    return set(j, Motion::kRevoluteAxis, r->axis);
  if (as<JC::JointModelRUBX>(joint)) return set(j, Motion::kUnboundedX, x);
  if (as<JC::JointModelRUBY>(joint)) return set(j, Motion::kUnboundedY, y);
  if (as<JC::JointModelRUBZ>(joint)) return set(j, Motion::kUnboundedZ, z);
  if (const auto* u = as<JC::JointModelRevoluteUnboundedUnaligned>(joint))
    return set(j, Motion::kUnboundedAxis, u->axis);
  if (as<JC::JointModelPX>(joint)) return set(j, Motion::kPrismaticX, x);
  if (as<JC::JointModelPY>(joint)) return set(j, Motion::kPrismaticY, y);
  if (as<JC::JointModelPZ>(joint)) return set(j, Motion::kPrismaticZ, z);
  if (const auto* p = as<JC::JointModelPrismaticUnaligned>(joint))
    return set(j, Motion::kPrismaticAxis, p->axis);
  return false;
}

}  // namespace

std::unique_ptr<const Chain> chain_of(const pn::Model& model, pn::FrameIndex frame) {
  auto chain = std::make_unique<Chain>();
  chain->nq = static_cast<std::size_t>(model.nq);
  chain->nv = static_cast<std::size_t>(model.nv);
  const auto& f = model.frames[frame];
  const auto& support = model.supports[f.parentJoint];
  for (std::size_t k = 1; k < support.size(); ++k) {  // support[0] is the universe
    const auto index = support[k];
    const auto& joint = model.joints[index];
    ChainJoint j;
    if (!motion_of(joint, j)) return nullptr;
    j.iq = static_cast<std::size_t>(joint.idx_q());
    j.iv = static_cast<std::size_t>(joint.idx_v());
    j.placement = rigid_of(model.jointPlacements[index]);
    chain->joints.push_back(j);
  }
  chain->frame = rigid_of(f.placement);
  return chain;
}

}  // namespace cukekin::pin

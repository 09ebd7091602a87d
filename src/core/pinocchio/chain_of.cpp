// The chain of chain.hpp read off a Pinocchio model: the joints that carry one frame,
// with their placements, motions and indices; nullptr where a joint is of a type the
// chain kernels do not cover (free-flyer, spherical, planar, helical, universal,
// translation, ellipsoid, composite, mimic), whose frames keep Pinocchio's own path.
#include <memory>
#include <string>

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

std::string joint_text(const pn::Model& model, std::size_t j) {
  return "joint " + std::to_string(j) + " (" + model.names[j] + ")";
}

// Whether [first, first + count) lies inside [0, size).
bool inside(long first, long count, long size) {
  return first >= 0 && count >= 0 && count <= size && first <= size - count;
}

}  // namespace

std::string model_inconsistency(const pn::Model& model) {
  const auto nj = static_cast<std::size_t>(std::max(model.njoints, 0));
  const long nq = model.nq, nv = model.nv;
  if (model.njoints < 1 || model.joints.size() != nj || model.parents.size() != nj ||
      model.names.size() != nj || model.jointPlacements.size() != nj ||
      model.supports.size() != nj || model.idx_qs.size() != nj || model.nqs.size() != nj ||
      model.idx_vs.size() != nj || model.nvs.size() != nj)
    return "its joint tables (joints, parents, names, placements, supports, indices) are not "
           "all njoints = " + std::to_string(model.njoints) + " long";
  if (nq < 0 || nv < 0 || model.lowerPositionLimit.size() != nq ||
      model.upperPositionLimit.size() != nq || model.velocityLimit.size() != nv)
    return "its position limits are not nq = " + std::to_string(nq) +
           " long or its velocity limits not nv = " + std::to_string(nv) + " long";
  for (std::size_t j = 1; j < nj; ++j) {
    const auto& joint = model.joints[j];
    if (!inside(joint.idx_q(), joint.nq(), nq) || !inside(model.idx_qs[j], model.nqs[j], nq))
      return joint_text(model, j) + " has idx_q " + std::to_string(joint.idx_q()) + " and nq " +
             std::to_string(joint.nq()) + " outside the model's nq = " + std::to_string(nq);
    if (!inside(joint.idx_v(), joint.nv(), nv) || !inside(model.idx_vs[j], model.nvs[j], nv))
      return joint_text(model, j) + " has idx_v " + std::to_string(joint.idx_v()) + " and nv " +
             std::to_string(joint.nv()) + " outside the model's nv = " + std::to_string(nv);
    if (model.parents[j] >= j)
      return joint_text(model, j) + " has parent " + std::to_string(model.parents[j]) +
             ", not a joint before it";
    const auto& support = model.supports[j];
    if (support.empty() || support.front() != 0 || support.back() != j)
      return joint_text(model, j) + " has a support that does not run from the universe to it";
    for (std::size_t k = 1; k < support.size(); ++k)
      if (support[k] <= support[k - 1] || support[k] >= nj)
        return joint_text(model, j) + " has a support entry " + std::to_string(support[k]) +
               " that is no joint of the chain";
  }
  if (model.frames.size() != static_cast<std::size_t>(std::max(model.nframes, 0)))
    return "its frame list is not nframes = " + std::to_string(model.nframes) + " long";
  for (std::size_t f = 0; f < model.frames.size(); ++f) {
    const auto& frame = model.frames[f];
    if (frame.parentJoint >= nj)
      return "frame " + std::to_string(f) + " (" + frame.name + ") has parentJoint " +
             std::to_string(frame.parentJoint) + ", but the model has " + std::to_string(nj) +
             " joints";
    if (frame.parentFrame >= model.frames.size())
      return "frame " + std::to_string(f) + " (" + frame.name + ") has parentFrame " +
             std::to_string(frame.parentFrame) + ", but the model has " +
             std::to_string(model.frames.size()) + " frames";
  }
  return "";
}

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

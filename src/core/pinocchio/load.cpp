// Loading a Pinocchio model from URDF text or from its serialized form (Boost
// serialization: a translation unit of its own, as it is the slow one to compile), and
// what the Python layer reads of its joints once per model.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "pinocchio/arm.hpp"
#include "pinocchio/model_impl.hpp"
#include "pinocchio/parsers/urdf.hpp"
#include "pinocchio/serialization.hpp"

namespace cukekin::pin {

// URDF <mimic> joints are honoured with mimic = true: a mimic joint follows its primary and
// takes no configuration entry of its own, as yourdfpy and ROS read it. Pinocchio's own
// algorithms (forwardKinematics) expand q: no caller expands it.
Robot Robot::from_urdf_xml(const std::string& xml, bool mimic) {
  pn::Model model;
  try {
    pn::urdf::buildModelFromXML(xml, model, /*verbose=*/false, mimic);
  } catch (const std::exception& exc) {
    throw std::runtime_error(exc.what());
  }
  return Robot(std::make_shared<const ModelImpl>(std::move(model)));
}

// A model whose indices do not fit together throws std::invalid_argument (ModelImpl).
Robot Robot::from_serialized(const std::string& text) {
  pn::Model model;
  try {
    model.loadFromString(text);
  } catch (const std::exception& exc) {
    throw std::runtime_error(exc.what());
  }
  return Robot(std::make_shared<const ModelImpl>(std::move(model)));
}

std::vector<JointRead> Robot::joint_reads() const {
  const pn::Model& model = impl_->model;
  std::vector<JointRead> out(model.joints.size());
  for (std::size_t j = 1; j < model.joints.size(); ++j) {
    const pn::JointModel& joint = model.joints[j];
    JointRead& read = out[j];
    read.q = joint.idx_q();
    using Mimic = pn::JointCollectionDefault::JointModelMimic;
    if (const auto* mimic = boost::get<Mimic>(&joint.toVariant())) {
      // idx_q of a mimic joint is its primary's; it reads as many entries as the joint it copies
      read.kind = mimic->jmodel().shortname();
      read.nq = mimic->jmodel().nq();
      read.scaling = mimic->scaling();
      read.offset = mimic->offset();
    } else {
      read.kind = joint.shortname();
      read.nq = joint.nq();
    }
  }
  return out;
}

}  // namespace cukekin::pin

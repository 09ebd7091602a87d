// Loading a Pinocchio model from URDF text or from its serialized form (Boost
// serialization: a translation unit of its own, as it is the slow one to compile).
#include <memory>
#include <stdexcept>
#include <string>

#include "pinocchio/arm.hpp"
#include "pinocchio/model_impl.hpp"
#include "pinocchio/parsers/urdf.hpp"
#include "pinocchio/serialization.hpp"

namespace cukekin::pin {

// URDF <mimic> joints are honoured (mimic = true): a mimic joint follows its primary and
// takes no configuration entry of its own, as yourdfpy and ROS read it.
Model Model::from_urdf_xml(const std::string& xml) {
  pn::Model model;
  try {
    pn::urdf::buildModelFromXML(xml, model, /*verbose=*/false, /*mimic=*/true);
  } catch (const std::exception& exc) {
    throw std::runtime_error(exc.what());
  }
  return Model(std::make_shared<const ModelImpl>(std::move(model)));
}

// A model whose indices do not fit together throws std::invalid_argument (ModelImpl).
Model Model::from_serialized(const std::string& text) {
  pn::Model model;
  try {
    model.loadFromString(text);
  } catch (const std::exception& exc) {
    throw std::runtime_error(exc.what());
  }
  return Model(std::make_shared<const ModelImpl>(std::move(model)));
}

std::string Model::serialized() const { return impl_->model.saveToString(); }

}  // namespace cukekin::pin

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

Model Model::from_urdf_xml(const std::string& xml) {
  pn::Model model;
  try {
    pn::urdf::buildModelFromXML(xml, model);
  } catch (const std::exception& exc) {
    throw std::runtime_error(exc.what());
  }
  return Model(std::make_shared<const ModelImpl>(std::move(model)));
}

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

// Loading a Pinocchio model from URDF text or from its serialized form (Boost
// serialization: a translation unit of its own, as it is the slow one to compile), and
// what the Python layer reads of its joints once per model.
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "pinocchio/arm.hpp"
#include "pinocchio/model_impl.hpp"
#include "pinocchio/parsers/urdf.hpp"
#include "pinocchio/serialization.hpp"

namespace cukekin::pin {

Robot::Robot(std::shared_ptr<const ModelImpl> impl)
    : impl_(std::move(impl)), geometry_(std::make_shared<GeometryStore>()) {}

std::uint64_t Robot::serial() const { return impl_->serial; }

std::shared_ptr<const ArmGeometry> Robot::geometry(const std::string& key) const {
  for (const auto& slot : geometry_->slots) {
    const GeometryEntry* entry = slot.load(std::memory_order_acquire);
    if (entry == nullptr) break;  // slots fill in order
    if (entry->key == key) return entry->shapes;
  }
  return nullptr;
}

bool meshes_take(const std::int32_t* kinds, const double* params, std::size_t n,
                 std::size_t vertices, std::size_t triangles) {
  double v = 0, t = 0;  // exact: whole numbers far below 2^53
  for (std::size_t g = 0; g < n; ++g) {
    if (kinds[g] != ArmGeometry::kMeshKind) continue;
    const double nv = params[3 * g], nt = params[3 * g + 1];
    if (!(nv >= 0 && nt >= 0 && nv < 2147483648.0 && nt < 2147483648.0) ||
        nv != std::floor(nv) || nt != std::floor(nt))
      return false;
    v += nv;
    t += nt;
  }
  return v == static_cast<double>(vertices) && t == static_cast<double>(triangles);
}

std::shared_ptr<const ArmGeometry> Robot::keep_geometry(const std::string& key,
                                                        ArmGeometry shapes) const {
  const std::size_t n = shapes.size();
  if (shapes.names.size() != n || shapes.links.size() != n || shapes.params.size() != 3 * n ||
      shapes.placements.size() != 12 * n || shapes.joints.size() != n ||
      shapes.vertices.size() % 3 != 0 || shapes.triangles.size() % 3 != 0)
    throw std::invalid_argument(
        "geometry: names, links, kinds, joints (n,), params (n, 3), placements (n, 12), "
        "vertices (V, 3), triangles (T, 3)");
  if (!meshes_take(shapes.kinds.data(), shapes.params.data(), n, shapes.vertices.size() / 3,
                   shapes.triangles.size() / 3))
    throw std::invalid_argument(
        "geometry: the mesh shapes' vertex and triangle counts are not the arrays' sizes");
  const auto njoints = impl_->model.joints.size();
  for (const std::int32_t joint : shapes.joints)
    if (joint < 0 || static_cast<std::size_t>(joint) >= njoints)
      throw std::invalid_argument("geometry: a joint index out of range");
  shapes.serial = impl_->serial;
  auto mine = std::make_unique<const GeometryEntry>(
      GeometryEntry{key, std::make_shared<const ArmGeometry>(std::move(shapes))});
  for (auto& slot : geometry_->slots) {
    const GeometryEntry* entry = slot.load(std::memory_order_acquire);
    if (entry == nullptr) {
      if (slot.compare_exchange_strong(entry, mine.get(), std::memory_order_acq_rel)) {
        return mine.release()->shapes;  // owned by the store now
      }  // else another thread filled this slot first: `entry` holds its entry
    }
    if (entry->key == key) return entry->shapes;  // the first kept wins
  }
  return mine->shapes;  // every slot taken by other keys: returned, not kept
}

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

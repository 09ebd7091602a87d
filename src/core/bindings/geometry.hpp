// The arm's collision geometry as Python holds it (_core.robot.Geometry): a handle on the
// one copy the Robot keeps (pinocchio/arm.hpp's ArmGeometry), bound in robot.cpp and
// taken by the collision Checker's binding (collision.cpp).
#pragma once

#include <memory>

#include "pinocchio/arm.hpp"

namespace cukekin::bindings {

struct GeometryHandle {
  std::shared_ptr<const cukekin::pin::ArmGeometry> shapes;  // never null
};

}  // namespace cukekin::bindings

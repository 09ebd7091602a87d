// The families of the one extension module cukekin._core: each binding file fills its
// submodule (bindings/core.cpp creates them and holds the module's only NB_MODULE).
#pragma once

#include <nanobind/nanobind.h>

namespace cukekin::bindings {

void bind_ik(nanobind::module_& m);      // cukekin._core.ik: the closed form, status codes
void bind_kin(nanobind::module_& m);     // cukekin._core.kin: FK, Jacobians, the cycloid
void bind_robot(nanobind::module_& m);   // cukekin._core.robot: the Robot (a Pinocchio model)
void bind_col(nanobind::module_& m);     // cukekin._core.col: collision checks, mesh files
void bind_motion(nanobind::module_& m);  // cukekin._core.motion: time-optimal motions
void bind_plan(nanobind::module_& m);    // cukekin._core.plan: RRT-Connect on a col.Checker

}  // namespace cukekin::bindings

// cukekin._core: the one extension module of the compiled core, one submodule per family
// (as roboplan binds its core). Classes of one submodule are arguments of another's (the
// collision Checker is built from a robot.Robot): nanobind shares its types within the
// module. The SIMD path is chosen once, here, at import (bindings/simd.hpp).
#include <nanobind/nanobind.h>

#include <string>

#include "bindings/modules.hpp"
#include "bindings/simd.hpp"

namespace nb = nanobind;

NB_MODULE(_core, m) {
  m.doc() = "The compiled core of cukekin (C++ on Pinocchio and coal), one submodule per family.";
  // Objects held by module-level Python objects (an arm in a global, a cached kernel) live
  // until the interpreter's last moments, after nanobind's leak check: not leaks.
  nb::set_leak_warnings(false);
  cukekin::bindings::add_simd(m);
  // robot before col: the Checker's constructor names robot.Robot in its signature.
  nb::module_ ik = m.def_submodule("ik", "The cucumber arm's closed-form IK and the status codes.");
  cukekin::bindings::bind_ik(ik);
  nb::module_ kin = m.def_submodule("kin", "Forward kinematics, Jacobians and cycloidal trajectories.");
  cukekin::bindings::bind_kin(kin);
  nb::module_ robot = m.def_submodule("robot", "The Robot: a Pinocchio model, its batched kinematics and IK.");
  cukekin::bindings::bind_robot(robot);
  nb::module_ col = m.def_submodule("col", "Batched collision checks of a Robot against a scene, on coal.");
  cukekin::bindings::bind_col(col);
  nb::module_ motion = m.def_submodule("motion", "Time-optimal motions: via-point plans, paths, retargets.");
  cukekin::bindings::bind_motion(motion);
  const char* names[] = {"ik", "kin", "robot", "col", "motion"};
  // Importable by name (`from cukekin._core.col import Checker`, stubgen -m), as a package's
  // modules are: the import system finds them in sys.modules.
  nb::dict modules = nb::module_::import_("sys").attr("modules");
  for (const char* name : names) modules[(std::string("cukekin._core.") + name).c_str()] = m.attr(name);
}

// cukekin._core: the one extension module of the compiled core, one submodule per family
// (as roboplan binds its core). Classes of one submodule are arguments of another's (the
// collision Checker is built from a robot.Robot): nanobind shares its types within the
// module. The SIMD path is chosen once, here, at import (bindings/simd.hpp).
#include <nanobind/nanobind.h>

#include <string>
#include <utility>

#include "bindings/modules.hpp"
#include "bindings/simd.hpp"

namespace nb = nanobind;

NB_MODULE(_core, m) {
  m.doc() = "The compiled core of cukekin (C++ on Pinocchio and coal), one submodule per family.";
  // Objects held by module-level Python objects (an arm in a global, a cached kernel) live
  // until the interpreter's last moments, after nanobind's leak check: not leaks.
  nb::set_leak_warnings(false);
  cukekin::bindings::add_simd(m);
  // robot before col before plan: the Checker's constructor names robot.Robot in its
  // signature, plan_path names col.Checker. Each submodule is entered in sys.modules, so
  // that it imports by name as a package's module would (`from cukekin._core.col import Checker`, stubgen -m).
  using Bind = void (*)(nb::module_&);
  const std::pair<const char*, Bind> families[] = {
      {"ik", cukekin::bindings::bind_ik},       {"kin", cukekin::bindings::bind_kin},
      {"robot", cukekin::bindings::bind_robot}, {"col", cukekin::bindings::bind_col},
      {"motion", cukekin::bindings::bind_motion}, {"plan", cukekin::bindings::bind_plan}};
  // Each also gets a module spec (no loader: it is made here, with its parent), as an
  // imported module has one: importlib.util.find_spec("cukekin._core.col") raises
  // ValueError on a module in sys.modules whose __spec__ is None.
  nb::dict modules = nb::module_::import_("sys").attr("modules");
  nb::object module_spec = nb::module_::import_("importlib.machinery").attr("ModuleSpec");
  for (const auto& [name, bind] : families) {
    nb::module_ sub = m.def_submodule(name);
    bind(sub);
    const std::string full = std::string("cukekin._core.") + name;
    sub.attr("__spec__") = module_spec(nb::str(full.c_str()), nb::none());
    modules[full.c_str()] = sub;
  }
}

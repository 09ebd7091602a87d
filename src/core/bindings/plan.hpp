// The planner's binding (bindings/plan.cpp), added to a module by one call.
#pragma once

#include <nanobind/nanobind.h>

namespace cukekin::bindings {

// Defines plan_path on `m` (the module that binds col::Checker).
void bind_plan(nanobind::module_& m);

}  // namespace cukekin::bindings

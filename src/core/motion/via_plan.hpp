// A whole via-point plan in one call: the clamped cubic spline through the knots, its TOPP
// grid, the time-optimal law on it (motion/topp.hpp), then the fit to the controller clock
// (motion/path_law.hpp's fit_fastest), the knots' passage times.
//
// A limit of +inf is no limit. Every joint needs a finite velocity or acceleration limit
// (the caller checks).
#pragma once

#include <cstddef>
#include <vector>

#include "motion/path_law.hpp"

namespace cukekin {

struct ViaProblem {
  const double* knots;  // (K, J), K >= 2, consecutive rows distinct
  std::size_t count, joints;
  const double* vmax;  // (J,) > 0, inf for none
  const double* amax;  // (J,) > 0, inf for none
  const double* jmax;  // (J,) > 0, or null for no jerk limit
  double period;       // [s] > 0
  std::size_t grid_points;
  double max_samples;
};

// cancel: polled between rounds of the fit (may be null).
PlanStatus via_plan(const ViaProblem& p, SampledPlan& out, Cancel* cancel = nullptr);

}  // namespace cukekin

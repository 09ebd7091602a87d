// A whole via-point plan in one call: the clamped cubic spline through the knots, its TOPP
// grid, the time-optimal law on it (motion/topp.hpp), then the fit to the controller clock
// (cukekin/motion/_topp.py's `fit` and `fastest`, as plain loops):
//
// the law is sampled on the clock and slowed uniformly (time scaled by k: velocities by
// 1/k, accelerations by 1/k^2, jerks by 1/k^3) until every sample, and every finite
// difference of the samples, is within the limits, the last sample on a tick. With a jerk
// limit the law is also smoothed by a few moving windows (multiples of the time the jerk
// limit needs to build up the peak acceleration) and the shortest result is kept.
//
// A limit of +inf is no limit. Every joint needs a finite velocity or acceleration limit
// (the caller checks).
#pragma once

#include <cstddef>
#include <vector>

namespace cukekin {

enum class PlanStatus : int {
  kOk = 0,
  kInfeasible = 1,  // the limits admit no motion along the path (a rate unbounded)
  kTooLong = 2,     // more than max_samples periods
  kNoScale = 3,     // no time scale met the limits (not seen on a feasible path)
  kOverflow = 4,    // the knots' steps overflow float64
};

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

struct SampledPlan {
  std::size_t samples = 0;          // ticks + 1
  std::vector<double> q, dq, ddq;   // (samples, J)
  std::vector<double> marks;        // (K,) the knots' passage times [s]
  double window = 0.0, scale = 1.0;
};

PlanStatus via_plan(const ViaProblem& p, SampledPlan& out);

}  // namespace cukekin

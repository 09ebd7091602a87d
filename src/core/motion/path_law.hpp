// The time law s(t) of a TOPP solution, and its fit to the controller clock (the one copy,
// for via-point plans and straight lines alike).
//
// The law is piecewise quadratic between the grid nodes (d2s/dt2 constant on an interval),
// optionally averaged over a moving window of width w (a box filter: d2s/dt2 continuous,
// d3s/dt3 bounded, the motion w longer), and run `scale` times slower.
//
// fit_fastest samples the law on the clock and slows it uniformly (time scaled by k:
// velocities by 1/k, accelerations by 1/k^2, jerks by 1/k^3) until every sample, and every
// finite difference of the samples, is within the limits, the last sample on a tick. With a
// jerk limit the law is also smoothed by a few moving windows (multiples of the time the
// jerk limit needs to build up the peak acceleration) and the shortest result is kept.
// A limit of +inf is no limit.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "common/cancel.hpp"

namespace cukekin {

enum class PlanStatus : int {
  kOk = 0,
  kInfeasible = 1,  // the limits admit no motion along the path (a rate unbounded)
  kTooLong = 2,     // more than max_samples periods
  kNoScale = 3,     // no time scale met the limits (not seen on a feasible path)
  kOverflow = 4,    // the knots' steps overflow float64
  kStopped = 5,     // cancelled (Ctrl-C); the plan is unspecified
};

// s and its first three time derivatives at one time.
struct PathState {
  double s, sd, sdd, sddd;
};

class PathLaw {
 public:
  // s: the grid (N >= 2, increasing); x = (ds/dt)^2 there (>= 0).
  PathLaw(const std::vector<double>& s, const std::vector<double>& x);

  // Whether the end is reached in finite time.
  bool finite() const;
  // The TOPP time plus the window, before scaling [s].
  double base() const { return t_nodes_.back() + window; }
  double duration() const { return scale * base(); }
  // The time the unsmoothed, unscaled law reaches node i [s].
  double node_time(std::size_t i) const { return t_nodes_[i]; }

  // (s, ds/dt, d2s/dt2, d3s/dt3) at time t [s]; hints carry the node search between calls.
  PathState at(double t, std::size_t& hint_a, std::size_t& hint_b) const;

  double window = 0.0;  // [s]
  double scale = 1.0;   // >= 1

 private:
  struct Raw {
    double s, sd, sdd, area;
  };
  Raw raw(double t, std::size_t& hint) const;
  std::size_t node(double t, std::size_t hint) const;

  std::vector<double> s_, sd_, u_, t_nodes_, area_;
};

// A law sampled on the clock: sample i at time i * period.
struct SampledPlan {
  std::size_t samples = 0;          // ticks + 1
  std::vector<double> s;            // (samples,) the path parameter
  std::vector<double> q, dq, ddq;   // (samples, J)
  std::vector<double> marks;        // (K,) a via plan's knots' passage times [s]
  double window = 0.0, scale = 1.0;
};

// The joints of the path at n parameters s: q, dq/ds, d2q/ds2 and, when q_sss is not null,
// d3q/ds3, each (n, J) row-major. It may throw (the caller's exception passes through).
using PathJoints = std::function<void(const double* s, std::size_t n, double* q, double* q_s,
                                      double* q_ss, double* q_sss)>;

struct ClockFit {
  std::size_t joints;
  const double* vmax;  // (J,) > 0, inf for none
  const double* amax;  // (J,) > 0, inf for none
  const double* jmax;  // (J,) > 0, or null for no jerk limit
  double period;       // [s] > 0
  double max_samples;  // refuse a law longer than this many periods
  bool third;          // whether the path gives d3q/ds3 (the jerk at each sample counts)
  Cancel* cancel;      // polled between rounds and chunks of samples; may be null
};

// The shortest scaled (and, with a jerk limit, smoothed) copy of `law` whose clock samples
// meet the limits: into best and out. kOk, kInfeasible, kTooLong, kNoScale or kStopped.
PlanStatus fit_fastest(const PathLaw& law, const PathJoints& joints, const ClockFit& fit,
                       PathLaw& best, SampledPlan& out);

}  // namespace cukekin

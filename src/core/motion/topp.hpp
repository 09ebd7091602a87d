// Time-optimal path parameterisation by reachability analysis (the TOPP-RA idea:
// Pham & Pham, "A new approach to time-optimal path parameterization based on
// reachability analysis", IEEE T-RO 2018), for joint velocity and acceleration limits.
//
// A path q(s) is given on a grid s_0 < ... < s_{N-1} by its derivatives q_s = dq/ds and
// q_ss = d2q/ds2 (N, J). The state is x = (ds/dt)^2, the control u = d2s/dt2, constant on
// each grid interval, so x_{i+1} = x_i + 2 (s_{i+1} - s_i) u_i. At every grid point i
// and joint j:
//     dq  = q_s ds/dt                  ->  q_s^2 x <= vmax^2
//     ddq = q_s u + q_ss x             -> -amax <= q_s u + q_ss x <= amax
// Every constraint is linear in (u, x), so the set of x from which the end can still be
// reached (the controllable set K_i, an interval) follows from K_{i+1} in closed form:
// u is bounded below and above by lines in x, and "some u fits" is a set of linear
// inequalities in x. A backward pass computes every K_i; a forward pass takes the
// largest u that keeps x_{i+1} in K_{i+1}, which is time-optimal on the grid.
#pragma once

#include <cstddef>

namespace cukekin {

// Status of a parameterisation (exported to Python as TOPP_* constants).
enum class ToppStatus : int {
  kOk = 0,
  kInfeasible = 1,        // a grid point admits no state that reaches the end
  kStartUncontrollable = 2,  // the start state x_start is outside K_0
};

struct ToppProblem {
  std::size_t points, joints;
  const double* s;     // (N,) path parameter, increasing
  const double* q_s;   // (N, J) dq/ds
  const double* q_ss;  // (N, J) d2q/ds2
  const double* vmax;  // (J,) > 0 [rad/s]
  const double* amax;  // (J,) > 0 [rad/s^2]
  double x_start;      // (ds/dt)^2 at s_0
  double x_end;        // (ds/dt)^2 at s_{N-1}
};

// x: (N,) output, (ds/dt)^2 at the grid points. Returns the status; x is set only on kOk.
ToppStatus topp_reachability(const ToppProblem& p, double* x);

}  // namespace cukekin

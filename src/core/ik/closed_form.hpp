// The paper's closed-form inverse kinematics of the 4-DOF cucumber arm (Zhang et al.
// 2009), one kernel for the batch, the single-target and the every-branch paths.
//
// With the wrist constraint theta2 + theta3 + theta4 = pitch the tool point is
//   r = l2 cos t2 + l3 cos(t2 + t3) + l4 cos(pitch),  x = r cos t1,  y = r sin t1,
//   z = l1 + l2 sin t2 + l3 sin(t2 + t3) + l4 sin(pitch).
// Inverting as the paper does (pre-multiplying by A_1^-1):
//   theta1 = atan2(y, x) (element (3,4)); the back branch is theta1 + pi, r -> -r;
//   the wrist point (u, w) = (waist r - l4 cos pitch, z - (l1 + l4 sin pitch)) is a
//   planar two-link problem (elements (1,4), (2,4)): with rho^2 = u^2 + w^2,
//     2 l2 l3 cos t3 = rho^2 - (l2^2 + l3^2)
//     2 l2 l3 sin t3 = elbow sqrt((L^2 - rho^2)(rho^2 - D^2)),  L = l2 + l3, D = l2 - l3
//   (the product form keeps its precision as the elbow straightens);
//   theta2 = atan2(w, u) - atan2(l3 sin t3, l2 + l3 cos t3), folded into one atan2
//   by the angle-difference identity: theta2 = atan2(w a - u b, u a + w b) with
//   a = rho^2 + l2^2 - l3^2 and b = 2 l2 l3 sin t3 (both scaled by 2 l2);
//   theta4 = pitch - (theta2 + theta3).
//
// Branches (waist, elbow) in the default order of preference: (+1,-1) the paper's,
// (+1,+1), (-1,-1), (-1,+1). A row's answer is a function of that row alone (the
// same bits in a batch of any size and in a single call), computed in blocks of
// rows on the stack: no shared scratch, re-entrant, no allocation.
#pragma once

#include <cstddef>
#include <cstdint>

#include "common/cancel.hpp"
#include "common/status.hpp"

namespace cukekin::ik {

using cukekin::Status;  // common/status.hpp: the one enum of every solver

// How the answer of a row is chosen among the four branches.
enum class Mode : int {
  first_valid = 0,  // the first valid branch in the order above
  nearest = 1,      // the valid branch nearest q_near (Euclidean in joint space)
  all = 2,          // every branch, each with its own status
};

// The limit tolerance of a row is sized to the solver's own rounding error, which
// grows as the elbow straightens: measured on FK images of in-limit configurations
// (docs/ik.md), the largest angle error of a row is at most 6.2 eps (1 + rho^2 / S),
// S = 2 l2 l3 |sin theta3| (the kernel's sqrt product). An angle at most
//   tolerance = min(kLimitTolerance * (1 + rho^2 / S), kLimitToleranceMax)
// outside a limit is rounding, not a violation: it is clipped onto the limit.
inline constexpr double kLimitTolerance = 16.0 * 2.220446049250313e-16;
inline constexpr double kLimitToleranceMax = 9.313225746154785e-10;  // 2^-30 rad

// Relative: a wrist point this far past full stretch (as a fraction of (l2 + l3)^2)
// is on the boundary, by the rounding of its own FK, not out of reach.
inline constexpr double kReachTolerance = 8.0 * 2.220446049250313e-16;

struct Geometry {
  double l1, l2, l3, l4;
  double lower[4], upper[4];
};

// Numbers derived once from a Geometry.
struct Solver {
  explicit Solver(const Geometry& g);
  Geometry g;
  double k0;     // l2^2 + l3^2
  double full2;  // (l2 + l3)^2
  double fold2;  // (l2 - l3)^2
  double ab;     // l2^2 - l3^2
  double clamp;  // most negative sin^2 product still on the boundary
};

// One call over rows [0, n): the inputs const, the outputs preallocated.
struct Rows {
  const double* target;     // n x 3, row-major
  const double* pitch;      // n values, or 1 when pitch_stride == 0
  std::size_t pitch_stride; // 0 or 1
  const double* q_near;     // n x 4, or 1 x 4 when near_stride == 0; nullptr: none
  std::size_t near_stride;  // 0 or 4
  double* q;                // n x 4 (Mode::all: n x 4 x 4, branch then joint)
  std::int8_t* status;      // n (Mode::all: n x 4)
  double* target_copy = nullptr;  // n x 3: a copy of target made while reading it, or none
};

// Rows [lo, hi) of `rows`, on the calling thread.
void solve_range(const Solver& s, Mode mode, const Rows& rows, std::size_t lo, std::size_t hi);

// All rows, split over the cores (cukekin::parallel_for).
void solve(const Solver& s, Mode mode, const Rows& rows, std::size_t n, Cancel* cancel = nullptr);

}  // namespace cukekin::ik

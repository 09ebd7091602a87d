// Cycloidal joint moves (the paper's Eqs. (14)-(19)) sampled at many times, many moves.
//
// With tau = clip((t - t0) / T, 0, 1):
//     s = tau - sin(2 pi tau) / (2 pi),  s' = 1 - cos(2 pi tau),  s'' = 2 pi sin(2 pi tau),
//     q = q0 + step s (qf exactly once tau = 1),  dq = (delta / T) s',  ddq = (delta / T^2) s''.
// sin(2 pi tau) = 2 sin(pi u) cos(pi u) and 1 - cos(2 pi tau) = 2 sin^2(pi u) with
// u = tau - rint(tau) in [-1/2, 1/2]: no cancellation near the ends, exactly 0 there.
//
// Per move b: t0[b], duration[b]; per (move, joint): q0, step (q0 + step == qf where
// possible), qf, rate = delta / T, accel = delta / T^2 (all (B, J) row-major). Outputs
// (B, J, N) row-major: each joint's time series contiguous. float64 or float32 outputs,
// computed in float64 and rounded once.
#pragma once

#include "common/cancel.hpp"

#include <cstddef>

namespace cukekin {

struct CycloidMoves {
  std::size_t moves, joints, samples;
  const double* t;         // (N,) [s]
  const double* t0;        // (B,) [s]
  const double* duration;  // (B,) [s]
  const double* q0;        // (B, J) [rad]
  const double* step;      // (B, J) [rad]
  const double* qf;        // (B, J) [rad]
  const double* rate;      // (B, J) [rad/s]
  const double* accel;     // (B, J) [rad/s^2]
};

// cancel (common/cancel.hpp, may be nullptr): asked between chunks of a threaded call; once
// it says stop, the samples not yet written are left as they were.
void cycloid_sample(const CycloidMoves& m, double* q, double* dq, double* ddq, Cancel* cancel = nullptr);
void cycloid_sample(const CycloidMoves& m, float* q, float* dq, float* ddq, Cancel* cancel = nullptr);

}  // namespace cukekin

// Forward kinematics and Jacobians of any revolute D-H chain, standard or modified.
//
// Standard (the paper's): A_i = Rz(q_i + theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), joint i
// turns about z_{i-1}. Modified (Craig): A_i = Rx(alpha_i) Tx(a_i) Rz(q_i + theta_i)
// Tz(d_i), joint i turns about z_i. The chain is base * A_1 ... A_n * tool.
//
// The twist and offset enter as their cosines and sines, computed by the caller
// (exact 0 and +-1 at right angles, so a 90 deg twist is exact), and each joint's own
// sine and cosine is rotated by the offset's: q_i + theta_i is never formed, so huge
// angles keep their precision, as in Pinocchio's product of rotations.
//
// q is row-major (rows, n) [rad]; transforms (rows, 4, 4); Jacobians (rows, 6, n),
// rows [v; w] of the tool point in base-frame axes (LOCAL_WORLD_ALIGNED). `stream`:
// non-temporal stores for large outputs (stream.hpp). Each returns the first row of q
// holding a NaN or an infinity, or rows when every number is finite.
#pragma once

#include <cstddef>
#include <vector>

namespace cukekin {

struct DHChain {
  bool modified = false;
  std::vector<double> a, d, cos_alpha, sin_alpha, cos_theta, sin_theta;  // per joint
  double base[12] = {};  // dh0-to-base, rows 0-2 of the 4x4, row-major
  double tool[12] = {};  // tool-to-dhn, rows 0-2 of the 4x4, row-major
  std::size_t n() const { return a.size(); }
};

std::size_t dh_fk(const DHChain& chain, const double* q, std::size_t rows, double* out,
                  bool stream = false);
std::size_t dh_jacobian(const DHChain& chain, const double* q, std::size_t rows, double* out,
                        bool stream = false);

}  // namespace cukekin

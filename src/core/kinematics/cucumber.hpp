// The cucumber arm's closed-form forward kinematics and Jacobian (Zhang et al. 2009).
//
// alpha = (90, 0, 0, -90) deg and no offsets: shoulder, elbow and wrist form a planar
// chain in the plane of the waist angle,
//     r = l2 c2 + l3 c23 + l4 c234,   z = l1 + l2 s2 + l3 s23 + l4 s234,
//     p = (c1 r, s1 r, z),
//     R = [[c1 c234, -s1, -c1 s234], [s1 c234, c1, -s1 s234], [s234, 0, c234]].
// c23, s23, c234, s234 come from each joint's own sine and cosine by the angle-sum
// formulas, not from cos(q2 + q3): the sum of two huge angles loses their precision,
// the product of their rotations (what Pinocchio computes) does not.
// The Jacobian's columns are z0 x p for the waist and (-c1 h_k, -s1 h_k, rho_k) for
// the others, with (rho_k, h_k) the tool's radial and vertical offset from joint k.
//
// Rows are independent; q is row-major (rows, 4) [rad], outputs row-major and
// preallocated: transforms (rows, 4, 4), positions (rows, 3), Jacobians (rows, 6, 4)
// with rows [v; w] in base-frame axes. `stream`: write with non-temporal stores (large
// outputs; see stream.hpp). A non-finite row gives non-finite output in
// that row only. Each returns the first row of q holding a NaN or an infinity, or rows when
// every number is finite (the same on every SIMD path): the caller's finiteness proof.
#pragma once

#include <cstddef>

namespace cukekin {

struct CucumberGeometry {
  double l1, l2, l3, l4;  // [m]
};

std::size_t cucumber_fk(const CucumberGeometry& g, const double* q, std::size_t rows, double* out,
                        bool stream = false);
std::size_t cucumber_position(const CucumberGeometry& g, const double* q, std::size_t rows,
                              double* out, bool stream = false);
std::size_t cucumber_jacobian(const CucumberGeometry& g, const double* q, std::size_t rows,
                              double* out, bool stream = false);

}  // namespace cukekin

// Vectorisable sine and cosine of float64 arrays (fdlibm's kernels, branch-free).
//
// Written so that GCC's auto-vectoriser turns the loop into SIMD code for the
// target of the function it is inlined into (the kernels are compiled once per
// target by CUKEKIN_DISPATCH and chosen at import: common/simd.hpp): a Cody-Waite reduction
// by pi/2 in three parts, fdlibm's degree-13/14 polynomials on [-pi/4, pi/4], and
// the quadrant applied with integer bit operations (no comparisons, no branches).
//
// Accuracy: for |x| <= kSinCosVectorBound the reduction is exact to ~1 ulp of the
// reduced argument; the results are within 2 ulp of the correctly rounded values
// (tests/test_kin_core.py holds them to numpy within 2 ulp of 1). Beyond the bound,
// and for NaN and infinities, libm's sin/cos (exact Payne-Hanek reduction in glibc)
// are used element by element, so angles of any size keep full precision.
//
// Must be compiled without -ffast-math and with -ffp-contract=off: the rounding
// trick and the bit-for-bit equality of the single and batch paths depend on it.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "common/simd.hpp"

namespace cukekin {

// 2^20: the multiples of pi/2 stay below 2^20, so k * P1 and k * P2 are exact.
constexpr double kSinCosVectorBound = 1048576.0;

namespace detail {

CUKEKIN_INLINE std::uint64_t bits_of(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

CUKEKIN_INLINE double double_of(std::uint64_t u) {
  double x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

// sin and cos of one element on the vector path (valid for |x| <= kSinCosVectorBound).
CUKEKIN_INLINE void sincos_poly(double x, double& c_out, double& s_out) {
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  constexpr double kP1 = 1.57079632673412561417e+00;   // first 33 bits of pi/2
  constexpr double kP2 = 6.07710050630396597660e-11;   // next 33 bits
  constexpr double kP3 = 2.02226624871116645580e-21;   // next 33 bits
  constexpr double kP3t = 8.47842766036889956997e-32;  // pi/2 - kP1 - kP2 - kP3
  const double shifted = x * kTwoOverPi + kRound;
  const double k = shifted - kRound;
  const std::uint64_t quadrant = bits_of(shifted);  // low bits: k mod 2^51, two's complement
  double r = x - k * kP1;
  r = r - k * kP2;
  r = r - k * kP3;
  r = r - k * kP3t;
  const double z = r * r;
  // fdlibm __kernel_sin (tail term dropped: the reduction error is below 1 ulp of r).
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const double ps = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  const double sin_r = r + (z * r) * (S1 + z * ps);
  // fdlibm __kernel_cos: 1 - z/2 split so that the rounding of 1 - z/2 is recovered.
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double pc = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
  const double hz = 0.5 * z;
  const double w = 1.0 - hz;
  const double cos_r = w + (((1.0 - w) - hz) + z * pc);
  // Quadrant q: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s).
  const std::uint64_t swap = std::uint64_t{0} - (quadrant & 1u);
  const std::uint64_t sb = bits_of(sin_r), cb = bits_of(cos_r);
  const std::uint64_t so = ((sb & ~swap) | (cb & swap)) ^ ((quadrant & 2u) << 62);
  const std::uint64_t co = ((cb & ~swap) | (sb & swap)) ^ (((quadrant + 1u) & 2u) << 62);
  s_out = double_of(so);
  c_out = double_of(co);
}

}  // namespace detail

// c[i] = cos(x[i]), s[i] = sin(x[i]) for i < n. x, c and s must not overlap.
CUKEKIN_INLINE void sincos_array(const double* __restrict x, double* __restrict c, double* __restrict s,
                         int n) {
  std::int64_t outside = 0;  // an integer or-reduction: it vectorises, a bool's does not
  for (int i = 0; i < n; ++i) {
    detail::sincos_poly(x[i], c[i], s[i]);
    outside |= std::fabs(x[i]) <= kSinCosVectorBound ? std::int64_t{0} : std::int64_t{1};
  }
  if (outside == 0) return;
  for (int i = 0; i < n; ++i) {
    if (!(std::fabs(x[i]) <= kSinCosVectorBound)) {  // huge, infinite or NaN: libm
      s[i] = std::sin(x[i]);
      c[i] = std::cos(x[i]);
    }
  }
}

}  // namespace cukekin

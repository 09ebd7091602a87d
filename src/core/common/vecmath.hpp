// Branch-free elementary functions that GCC and Clang vectorise inside plain loops.
//
// Only IEEE-754 +, -, *, /, sqrt, comparisons and selects: no libm call, so a loop
// over them becomes SIMD code at whatever width the caller's translation unit (or
// CUKEKIN_DISPATCH build) allows, and the results are the same bits on every width
// (compile with -ffp-contract=off: no FMA contraction, which would change bits).
//
// Accuracy: atan2 within 2 ulp of libm's over finite arguments from 1e-300 to 1e300
// except (0, 0), which the kernels never pass (they substitute their own value on the
// base axis); tested through `_core.ik.atan2` by
// tests/test_analytic_ik.py::test_kernel_atan2_is_within_two_ulp_of_libm.
#pragma once

#include <cfloat>
#include <cmath>

namespace cukekin::vm {

inline double select(bool c, double a, double b) { return c ? a : b; }

// atan(num / den) for 0 <= num <= den, den > 0 (else 0): Cephes' rational
// approximation (peak relative error about 1.9e-16 on its reduced range), with the
// reduction t > 0.66 -> pi/4 + atan((t - 1) / (t + 1)) carried with the extra bits of
// pi/4. The reduced argument is one division, (num - den) / (num + den) or num / den.
inline double atan_ratio(double num, double den) {
  constexpr double P0 = -8.750608600031904122785e-01, P1 = -1.615753718733365076637e+01,
                   P2 = -7.500855792314704667340e+01, P3 = -1.228866684490136173410e+02,
                   P4 = -6.485021904942025371773e+01;
  constexpr double Q0 = 2.485846490142306297962e+01, Q1 = 1.650270098316988542046e+02,
                   Q2 = 4.328810604912902668951e+02, Q3 = 4.853903996359136964868e+02,
                   Q4 = 1.945506571482613964425e+02;
  constexpr double PIO4 = 7.85398163397448278999e-01;
  constexpr double MOREBITS = 6.123233995736765886130e-17;  // pi/2 - PIO2 (double)
  const bool big = num > 0.66 * den;
  const double top = select(big, num - den, num), bottom = select(big, num + den, den);
  const double x = select(den > 0.0, top / bottom, 0.0);
  const double base = select(big, PIO4, 0.0);
  const double extra = select(big, 0.5 * MOREBITS, 0.0);
  const double z = x * x;
  const double p = (((P0 * z + P1) * z + P2) * z + P3) * z + P4;
  const double q = ((((z + Q0) * z + Q1) * z + Q2) * z + Q3) * z + Q4;
  return base + ((x * (z * p / q) + extra) + x);
}

inline constexpr double kPiHi = 3.14159265358979311600e+00, kPiLo = 1.22464679914735317720e-16;

// The angle of (|x|, |y|), in [0, pi/2]: the polynomial of the smaller over the larger,
// reflected about pi/4 when |y| > |x|. Both atan2 forms below start here.
inline double atan2_first_quadrant(double y, double x) {
  constexpr double PIO2_HI = 1.57079632679489655800e+00, PIO2_LO = 6.12323399573676603587e-17;
  const double ax = std::fabs(x), ay = std::fabs(y);
  const bool swap = ay > ax;
  const double num = select(swap, ax, ay), den = select(swap, ay, ax);
  const double a = atan_ratio(num, den);
  return select(swap, (PIO2_HI - a) + PIO2_LO, a);
}

// atan2(y, x) for finite (y, x) not both zero; odd in y exactly (copysign), so
// atan2(-y, x) == -atan2(y, x) bit for bit. Infinite or NaN arguments give some
// value (NaN or a finite angle): callers mask such rows by status.
inline double atan2(double y, double x) {
  const double a = atan2_first_quadrant(y, x);
  return std::copysign(select(x < 0.0, (kPiHi - a) + kPiLo, a), y);
}

// atan2(y, x) and atan2(-y, -x) (the angle plus pi, wrapped into (-pi, pi]) from one
// polynomial: the two differ only in the quadrant fix. Same bits as atan2() above.
inline void atan2_and_opposite(double y, double x, double& angle, double& opposite) {
  const double a = atan2_first_quadrant(y, x);
  const double flipped = (kPiHi - a) + kPiLo;
  angle = std::copysign(select(x < 0.0, flipped, a), y);
  opposite = std::copysign(select(-x < 0.0, flipped, a), -y);
}

// |v| <= DBL_MAX: false for NaN and both infinities, without a libm call.
inline bool finite(double v) { return std::fabs(v) <= DBL_MAX; }

}  // namespace cukekin::vm

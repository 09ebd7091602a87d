#include "ik/closed_form.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "common/parallel.hpp"
#include "common/simd.hpp"
#include "common/vecmath.hpp"

// The block solver is compiled for AVX-512, AVX2 and baseline x86-64 and one is chosen
// at import (common/simd.hpp); -ffp-contract=off keeps the bits the same on every width.

namespace cukekin::ik {

Solver::Solver(const Geometry& geometry) : g(geometry) {
  k0 = g.l2 * g.l2 + g.l3 * g.l3;
  full2 = (g.l2 + g.l3) * (g.l2 + g.l3);
  fold2 = (g.l2 - g.l3) * (g.l2 - g.l3);
  ab = g.l2 * g.l2 - g.l3 * g.l3;
  clamp = -kReachTolerance * full2 * (4.0 * g.l2 * g.l3);
}

namespace {

constexpr std::size_t kBlock = 64;  // rows per block (all of a block's work stays in L1)
constexpr std::size_t kLanes = 8;   // a block is padded to a multiple of this
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979311600e+00;
using Flag = std::uint64_t;  // same width as double: the vectoriser keeps one lane shape

// One branch's angles (clipped onto the limits) and whether it is valid.
struct Branch {
  alignas(64) double q[4][kBlock];
  alignas(64) Flag valid[kBlock];
};

// The work of one waist sign: the planar two-link problem of its wrist point.
struct Waist {
  alignas(64) double t1[kBlock], u[kBlock], rho2[kBlock], s3[kBlock], a[kBlock], t3[kBlock];
  alignas(64) Flag reach[kBlock], t1_ok[kBlock];
};

inline bool any(const Flag* f, std::size_t n) {
  Flag acc = 0;
  for (std::size_t i = 0; i < n; ++i) acc |= f[i];
  return acc != 0;
}

// Non-short-circuit (&): no control flow, so the loops stay vectorised.
inline bool within(double v, double lo, double hi) { return (v >= lo) & (v <= hi); }

inline double clip(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

// The wrist point and reach of one waist sign; t1 must be set.
inline void waist_reach(const Solver& s, double sign, const double* r, const double* c4,
                        const double* w, Waist& out, std::size_t n) {
  const double full2 = s.full2, fold2 = s.fold2, clamp = s.clamp, ab = s.ab;
  const double lo = s.g.lower[0], hi = s.g.upper[0];
  for (std::size_t i = 0; i < n; ++i) {
    const double u = sign * r[i] - c4[i];
    const double rho2 = u * u + w[i] * w[i];
    const double s3sq = (full2 - rho2) * (rho2 - fold2);
    out.u[i] = u;
    out.rho2[i] = rho2;
    out.reach[i] = s3sq >= clamp;  // false for NaN
    // A few ulp past full stretch (or full fold) is the straight (folded) elbow.
    out.s3[i] = std::sqrt(s3sq > 0.0 ? s3sq : 0.0);
    out.a[i] = rho2 + ab;
    // A first filter with the widest tolerance; finish_branch applies the row's own.
    out.t1_ok[i] = within(out.t1[i], lo - kLimitToleranceMax, hi + kLimitToleranceMax);
  }
}

// |theta3| of one waist sign: atan2(2 l2 l3 |sin t3|, 2 l2 l3 cos t3).
inline void elbow_angle(const Solver& s, Waist& wst, std::size_t n) {
  const double k0 = s.k0;
  for (std::size_t i = 0; i < n; ++i) wst.t3[i] = vm::atan2(wst.s3[i], wst.rho2[i] - k0);
}

// theta2 and theta4 of the branch (waist, elbow), its limit test and clipping.
inline void finish_branch(const Solver& s, const Waist& wst, double elbow, const double* w,
                          const double* pitch, const Flag* finite, Branch& out, std::size_t n) {
  const double l0 = s.g.lower[0], l1 = s.g.lower[1], l2 = s.g.lower[2], l3 = s.g.lower[3];
  const double u0 = s.g.upper[0], u1 = s.g.upper[1], u2 = s.g.upper[2], u3 = s.g.upper[3];
  for (std::size_t i = 0; i < n; ++i) {
    const double b = elbow * wst.s3[i];
    const double u = wst.u[i], a = wst.a[i];
    const double t2 = vm::atan2(w[i] * a - u * b, u * a + w[i] * b);
    const double t3 = elbow < 0.0 ? -wst.t3[i] : wst.t3[i];
    const double t4 = pitch[i] - (t2 + t3);
    const double t1 = wst.t1[i];
    // Sized to the rounding error (closed_form.hpp); S = 0 or NaN gives the cap.
    const double grown = kLimitTolerance * (1.0 + wst.rho2[i] / wst.s3[i]);
    const double tol = grown < kLimitToleranceMax ? grown : kLimitToleranceMax;
    const Flag ok = finite[i] & wst.reach[i] & Flag(within(t1, l0 - tol, u0 + tol)) &
                    Flag(within(t2, l1 - tol, u1 + tol)) &
                    Flag(within(t3, l2 - tol, u2 + tol)) & Flag(within(t4, l3 - tol, u3 + tol));
    out.valid[i] = ok;
    out.q[0][i] = clip(t1, l0, u0);
    out.q[1][i] = clip(t2, l1, u1);
    out.q[2][i] = clip(t3, l2, u2);
    out.q[3][i] = clip(t4, l3, u3);
  }
}

inline void invalidate(Branch& out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out.valid[i] = 0;
}

// Rows that still need branch `elbow` of this waist: reachable, t1 and t3 inside
// the limits, and (first_valid) no earlier branch valid. Returns whether any does.
inline bool wanted(const Solver& s, const Waist& wst, double elbow, const Flag* finite,
                   const Flag* taken, Flag* out, std::size_t n) {
  const double lo = s.g.lower[2], hi = s.g.upper[2];
  for (std::size_t i = 0; i < n; ++i) {
    const double t3 = elbow < 0.0 ? -wst.t3[i] : wst.t3[i];
    out[i] = finite[i] & wst.reach[i] & wst.t1_ok[i] &
             Flag(within(t3, lo - kLimitToleranceMax, hi + kLimitToleranceMax)) &
             (taken[i] ^ Flag(1));
  }
  return any(out, n);
}

// kOne: the block is one row, known when compiling, so every loop below is that row's
// straight-line code (no vector set-up around a loop of one); the same operations in
// the same order as a block's lane, so the same bits.
template <bool kOne>
__attribute__((always_inline)) inline void block(const Solver& s, Mode mode, const Rows& rows,
                                                 std::size_t lo, std::size_t m_rows) {
  const std::size_t m = kOne ? 1 : m_rows;
  // Full vectors (padded) for a batch; one target alone runs the loops once.
  const std::size_t n = m == 1 ? 1 : (m + kLanes - 1) / kLanes * kLanes;
  alignas(64) double x[kBlock], y[kBlock], z[kBlock], pitch[kBlock], c4[kBlock], w[kBlock];
  alignas(64) double r[kBlock];
  alignas(64) Flag finite[kBlock], axis[kBlock], taken[kBlock], want[kBlock];
  Waist front, back;
  Branch branch[4];
  bool have[4] = {true, false, false, false};  // which branches were computed

  // Load, padding the block with its last row (the padding's results are dropped).
  const double* target = rows.target + 3 * lo;
  for (std::size_t i = 0; i < m; ++i) {
    x[i] = target[3 * i];
    y[i] = target[3 * i + 1];
    z[i] = target[3 * i + 2];
  }
  if (rows.target_copy != nullptr) {
    // The result's own copy, of the values just read (never a second read of the caller's
    // buffer, which another thread may be rewriting): the target solved is the one recorded.
    double* copy = rows.target_copy + 3 * lo;
    for (std::size_t i = 0; i < m; ++i) {
      copy[3 * i] = x[i];
      copy[3 * i + 1] = y[i];
      copy[3 * i + 2] = z[i];
    }
  }
  for (std::size_t i = m; i < n; ++i) {
    x[i] = x[m - 1];
    y[i] = y[m - 1];
    z[i] = z[m - 1];
  }
  if (rows.pitch_stride == 0) {
    const double p = rows.pitch[0];
    // cos 0 = 1 and sin 0 = 0 exactly: pitch 0 (the paper's) needs no libm call.
    const double c = p == 0.0 ? s.g.l4 : s.g.l4 * std::cos(p);
    const double h = p == 0.0 ? s.g.l1 : s.g.l1 + s.g.l4 * std::sin(p);
    for (std::size_t i = 0; i < n; ++i) {
      pitch[i] = p;
      c4[i] = c;
      w[i] = z[i] - h;
    }
  } else {  // per-target pitch: libm's cos and sin per row (not vectorised)
    for (std::size_t i = 0; i < n; ++i) {
      const double p = rows.pitch[lo + std::min(i, m - 1)];
      pitch[i] = p;
      c4[i] = s.g.l4 * std::cos(p);
      w[i] = z[i] - (s.g.l1 + s.g.l4 * std::sin(p));
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    finite[i] = vm::finite(x[i]) & vm::finite(y[i]) & vm::finite(z[i]);
    const double r2 = x[i] * x[i] + y[i] * y[i];
    r[i] = std::sqrt(r2);
    axis[i] = r2 == 0.0;
    vm::atan2_and_opposite(y[i], x[i], front.t1[i], back.t1[i]);
  }
  // On the base axis theta1 is free: q_near's (clipped), else 0 clipped to the limits.
  if (any(axis, n)) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!axis[i]) continue;
      const std::size_t j = lo + std::min(i, m - 1);
      const double want_t1 = (mode == Mode::nearest) ? rows.q_near[j * rows.near_stride] : 0.0;
      const double t1 = clip(want_t1, s.g.lower[0], s.g.upper[0]);
      front.t1[i] = t1;
      back.t1[i] = std::remainder(t1 + kPi, 2.0 * kPi);
    }
  }

  // The paper's branch (+1, -1), always; the others only where a row may use them.
  const bool every = mode != Mode::first_valid;
  waist_reach(s, 1.0, r, c4, w, front, n);
  elbow_angle(s, front, n);
  finish_branch(s, front, -1.0, w, pitch, finite, branch[0], n);
  for (std::size_t i = 0; i < n; ++i) taken[i] = every ? 0 : branch[0].valid[i];
  if (wanted(s, front, 1.0, finite, taken, want, n)) {
    have[1] = true;
    finish_branch(s, front, 1.0, w, pitch, finite, branch[1], n);
  } else {
    invalidate(branch[1], n);
  }
  for (std::size_t i = 0; i < n; ++i) taken[i] |= every ? 0 : branch[1].valid[i];
  waist_reach(s, -1.0, r, c4, w, back, n);
  bool back_needed = false;
  for (std::size_t i = 0; i < n; ++i) {
    back_needed |= (finite[i] & back.reach[i] & back.t1_ok[i] & (taken[i] ^ Flag(1))) != 0;
  }
  if (back_needed) {
    elbow_angle(s, back, n);
    if (wanted(s, back, -1.0, finite, taken, want, n)) {
      have[2] = true;
      finish_branch(s, back, -1.0, w, pitch, finite, branch[2], n);
    } else {
      invalidate(branch[2], n);
    }
    for (std::size_t i = 0; i < n; ++i) taken[i] |= every ? 0 : branch[2].valid[i];
    if (wanted(s, back, 1.0, finite, taken, want, n)) {
      have[3] = true;
      finish_branch(s, back, 1.0, w, pitch, finite, branch[3], n);
    } else {
      invalidate(branch[3], n);
    }
  } else {
    invalidate(branch[2], n);
    invalidate(branch[3], n);
  }

  if (mode == Mode::all) {
    const Waist* waists[4] = {&front, &front, &back, &back};
    for (int k = 0; k < 4; ++k) {
      for (std::size_t i = 0; i < m; ++i) {
        const std::size_t row = (lo + i) * 4 + k;
        const bool ok = branch[k].valid[i];
        std::int8_t code = !finite[i]               ? NON_FINITE
                           : !waists[k]->reach[i]   ? OUT_OF_REACH
                           : !ok                    ? JOINT_LIMIT
                           : axis[i]                ? SINGULAR
                                                    : OK;
        rows.status[row] = code;
        for (int j = 0; j < 4; ++j) rows.q[row * 4 + j] = ok ? branch[k].q[j][i] : kNaN;
      }
    }
    return;
  }

  // Choose per row: the first valid branch, or the valid one nearest q_near.
  alignas(64) std::int64_t pick[kBlock];
  if (mode == Mode::first_valid) {
    for (std::size_t i = 0; i < n; ++i) {
      std::int64_t k = -1;
      k = branch[3].valid[i] ? 3 : k;
      k = branch[2].valid[i] ? 2 : k;
      k = branch[1].valid[i] ? 1 : k;
      pick[i] = branch[0].valid[i] ? 0 : k;
    }
  } else {
    alignas(64) double near[4][kBlock], scale[kBlock], best[kBlock];
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = lo + std::min(i, m - 1);
      const double* qn = rows.q_near + j * rows.near_stride;
      double big = 1.0;
      for (int k = 0; k < 4; ++k) {
        near[k][i] = qn[k];
        big = std::max(big, std::fabs(qn[k]));
      }
      // Distances in units of the largest |q_near|: no overflow for any finite q_near.
      scale[i] = 1.0 / big;
      pick[i] = -1;
      best[i] = 0.0;
    }
    for (int k = 0; k < 4; ++k) {
      if (!have[k]) continue;
      for (std::size_t i = 0; i < n; ++i) {
        double cost = 0.0;
        for (int j = 0; j < 4; ++j) {
          const double d = (branch[k].q[j][i] - near[j][i]) * scale[i];
          cost += d * d;
        }
        const bool better = (branch[k].valid[i] != 0) & ((pick[i] < 0) | (cost < best[i]));
        pick[i] = better ? k : pick[i];
        best[i] = better ? cost : best[i];
      }
    }
  }
  // The chosen branch's angles and the status, by selects (no data-dependent jumps:
  // a mixed batch would mispredict half of them), then stored row by row.
  alignas(64) double out[4][kBlock];
  alignas(64) std::int64_t code[kBlock];
  for (int j = 0; j < 4; ++j) {
    for (std::size_t i = 0; i < n; ++i) out[j][i] = pick[i] == 0 ? branch[0].q[j][i] : kNaN;
    for (int k = 1; k < 4; ++k) {
      if (!have[k]) continue;
      for (std::size_t i = 0; i < n; ++i) out[j][i] = pick[i] == k ? branch[k].q[j][i] : out[j][i];
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t failed = !finite[i] ? NON_FINITE : (front.reach[i] | back.reach[i]) ? JOINT_LIMIT : OUT_OF_REACH;
    code[i] = pick[i] >= 0 ? (axis[i] ? SINGULAR : OK) : failed;
  }
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t row = lo + i;
    rows.status[row] = static_cast<std::int8_t>(code[i]);
    for (int j = 0; j < 4; ++j) rows.q[row * 4 + j] = out[j][i];
  }
}

CUKEKIN_DISPATCH(solve_block, (const Solver& s, Mode mode, const Rows& rows, std::size_t lo, std::size_t m),
                 (s, mode, rows, lo, m)) {
  block<false>(s, mode, rows, lo, m);
}

CUKEKIN_DISPATCH(solve_row, (const Solver& s, Mode mode, const Rows& rows, std::size_t lo),
                 (s, mode, rows, lo)) {
  block<true>(s, mode, rows, lo, 1);
}

}  // namespace

void solve_range(const Solver& s, Mode mode, const Rows& rows, std::size_t lo, std::size_t hi) {
  for (std::size_t b = lo; b < hi; b += kBlock) {
    const std::size_t m = std::min(kBlock, hi - b);
    if (m == 1)
      solve_row(s, mode, rows, b);
    else
      solve_block(s, mode, rows, b, m);
  }
}

void solve(const Solver& s, Mode mode, const Rows& rows, std::size_t n, Cancel* cancel) {
  constexpr std::size_t grain = 16384;
  if (n <= grain) {  // not worth a thread (nor the affinity query of worker_count), nor a poll
    solve_range(s, mode, rows, 0, n);
    return;
  }
  parallel_for(n, grain, [&](std::size_t lo, std::size_t hi) { solve_range(s, mode, rows, lo, hi); }, cancel);
}

}  // namespace cukekin::ik

#include "kinematics/dh.hpp"

#include "common/blocks.hpp"
#include "common/simd.hpp"
#include "common/sincos.hpp"

namespace cukekin {
namespace {

constexpr int kBlock = 32;

// A block's frames (common/blocks.hpp): column x of the rotation is r[3 k], y r[3 k + 1],
// z r[3 k + 2] (k the base axis), origin p.
using Frames = BlockFrames<kBlock>;

// Joint i's point (its frame's origin) into rows 0-2 and its axis (the frame's z) into rows
// 3-5 of the Jacobian column i of each row (n columns); the caller finishes the column.
CUKEKIN_INLINE void record_axis(const Frames& f, int m, int n, int i, double* jac) {
  for (int r = 0; r < m; ++r) {
    double* col = jac + r * 6 * n + i;
    for (int k = 0; k < 3; ++k) {
      col[k * n] = f.p[k][r];
      col[(3 + k) * n] = f.r[3 * k + 2][r];
    }
  }
}

// Walks the chain for m rows of q; with jac != nullptr writes each joint's axis into
// rows 3-5 and its point into rows 0-2 of the Jacobian column (finished by the caller).
CUKEKIN_INLINE void walk(const DHChain& ch, const double* q, int m, Frames& f, double* jac) {
  const int n = static_cast<int>(ch.n());
  for (int k = 0; k < 3; ++k) {
    for (int r = 0; r < m; ++r) {
      f.r[3 * k][r] = ch.base[4 * k];
      f.r[3 * k + 1][r] = ch.base[4 * k + 1];
      f.r[3 * k + 2][r] = ch.base[4 * k + 2];
      f.p[k][r] = ch.base[4 * k + 3];
    }
  }
  double angle[kBlock], c[kBlock], s[kBlock];
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < m; ++r) angle[r] = q[r * n + i];
    sincos_array(angle, c, s, m);
    const double ct = ch.cos_theta[i], st = ch.sin_theta[i];
    if (!(ct == 1.0 && st == 0.0)) {
      for (int r = 0; r < m; ++r) {
        const double cr = c[r] * ct - s[r] * st;
        s[r] = s[r] * ct + c[r] * st;
        c[r] = cr;
      }
    }
    const double a = ch.a[i], d = ch.d[i], ca = ch.cos_alpha[i], sa = ch.sin_alpha[i];
    if (!ch.modified) {
      if (jac != nullptr) record_axis(f, m, n, i, jac);
      for (int k = 0; k < 3; ++k) {
        for (int r = 0; r < m; ++r) {
          const double u = c[r] * f.r[3 * k][r] + s[r] * f.r[3 * k + 1][r];
          const double v = c[r] * f.r[3 * k + 1][r] - s[r] * f.r[3 * k][r];
          const double zk = f.r[3 * k + 2][r];
          f.p[k][r] = f.p[k][r] + a * u + d * zk;
          f.r[3 * k][r] = u;
          f.r[3 * k + 1][r] = ca * v + sa * zk;
          f.r[3 * k + 2][r] = ca * zk - sa * v;
        }
      }
    } else {
      for (int k = 0; k < 3; ++k) {
        for (int r = 0; r < m; ++r) {
          const double yk = f.r[3 * k + 1][r], zk = f.r[3 * k + 2][r];
          f.p[k][r] = f.p[k][r] + a * f.r[3 * k][r];
          f.r[3 * k + 1][r] = ca * yk + sa * zk;
          f.r[3 * k + 2][r] = ca * zk - sa * yk;
        }
      }
      if (jac != nullptr) record_axis(f, m, n, i, jac);
      for (int k = 0; k < 3; ++k) {
        for (int r = 0; r < m; ++r) {
          const double xk = f.r[3 * k][r], yk = f.r[3 * k + 1][r];
          f.r[3 * k][r] = c[r] * xk + s[r] * yk;
          f.r[3 * k + 1][r] = c[r] * yk - s[r] * xk;
          f.p[k][r] = f.p[k][r] + d * f.r[3 * k + 2][r];
        }
      }
    }
  }
  // The tool frame: columns X = R t_0, Y = R t_1, Z = R t_2, P = p + R t_3.
  const double* t = ch.tool;
  for (int k = 0; k < 3; ++k) {
    for (int r = 0; r < m; ++r) {
      const double xk = f.r[3 * k][r], yk = f.r[3 * k + 1][r], zk = f.r[3 * k + 2][r];
      f.r[3 * k][r] = xk * t[0] + yk * t[4] + zk * t[8];
      f.r[3 * k + 1][r] = xk * t[1] + yk * t[5] + zk * t[9];
      f.r[3 * k + 2][r] = xk * t[2] + yk * t[6] + zk * t[10];
      f.p[k][r] = f.p[k][r] + (xk * t[3] + yk * t[7] + zk * t[11]);
    }
  }
}

// The first row of block lo (m rows of n) holding a non-finite number, if none was seen yet.
CUKEKIN_INLINE void note_nonfinite(const double* qb, std::size_t lo, int m, std::size_t n,
                                   std::size_t rows, std::size_t& bad) {
  prefetch_ahead<kBlock>(qb, n, rows - lo);  // the block after next's q (blocks.hpp)
  if (!all_finite(qb, n * static_cast<std::size_t>(m)) && bad == rows)
    bad = lo + first_nonfinite_row(qb, static_cast<std::size_t>(m), n);
}

}  // namespace

CUKEKIN_DISPATCH_RETURNING(std::size_t, dh_fk, (const DHChain& ch, const double* q, std::size_t rows, double* out, bool stream),
                 (ch, q, rows, out, stream)) {
  const std::size_t n = ch.n();
  alignas(64) double buf[kBlock * 16];
  Frames f;
  std::size_t bad = rows;
  over_blocks<kBlock>(rows, 16, buf, out, stream, [&](std::size_t lo, int m) CUKEKIN_LAMBDA_INLINE {
    note_nonfinite(q + n * lo, lo, m, n, rows, bad);
    walk(ch, q + n * lo, m, f, nullptr);
    put_transforms(f, m, buf);
  });
  return bad;
}

CUKEKIN_DISPATCH_RETURNING(std::size_t, dh_jacobian, (const DHChain& ch, const double* q, std::size_t rows, double* out, bool stream),
                 (ch, q, rows, out, stream)) {
  const std::size_t n = ch.n();
  constexpr std::size_t kBufJoints = 16;  // longer chains write straight into the output
  alignas(64) double buf[kBlock * 6 * kBufJoints];
  const bool buffered = n <= kBufJoints;
  Frames f;
  std::size_t bad = rows;
  for (std::size_t lo = 0; lo < rows; lo += kBlock) {
    const int m = static_cast<int>(rows - lo < kBlock ? rows - lo : kBlock);
    double* o = buffered ? buf : out + 6 * n * lo;
    note_nonfinite(q + n * lo, lo, m, n, rows, bad);
    walk(ch, q + n * lo, m, f, o);
    for (int r = 0; r < m; ++r) {
      double* jr = o + 6 * n * r;
      const double p0 = f.p[0][r], p1 = f.p[1][r], p2 = f.p[2][r];
      for (std::size_t i = 0; i < n; ++i) {
        // v_i = axis x (p_tool - point)
        const double w0 = jr[3 * n + i], w1 = jr[4 * n + i], w2 = jr[5 * n + i];
        const double d0 = p0 - jr[i], d1 = p1 - jr[n + i], d2 = p2 - jr[2 * n + i];
        jr[i] = w1 * d2 - w2 * d1;
        jr[n + i] = w2 * d0 - w0 * d2;
        jr[2 * n + i] = w0 * d1 - w1 * d0;
      }
    }
    if (buffered) put(out + 6 * n * lo, buf, static_cast<std::size_t>(m) * 6 * n, stream);
  }
  stream_fence(stream);
  return bad;
}

}  // namespace cukekin

#include "kinematics/cucumber.hpp"

#include "common/blocks.hpp"
#include "common/simd.hpp"
#include "common/sincos.hpp"

#include <cstring>

namespace cukekin {
namespace {

constexpr int kBlock = 64;  // rows per block: the block's columns stay in L1

struct Angles {
  double c1[kBlock], s1[kBlock], c2[kBlock], s2[kBlock];
  double c23[kBlock], s23[kBlock], c234[kBlock], s234[kBlock];
};

// Cosines and sines of the waist and of the partial sums q2, q2+q3, q2+q3+q4.
CUKEKIN_INLINE void angles(const double* q, int m, Angles& a) {
  alignas(64) double x[4][kBlock];
  double c3[kBlock], s3[kBlock], c4[kBlock], s4[kBlock];
  for (int r = 0; r < m; ++r) {  // the joints' columns, in one pass over the rows
    x[0][r] = q[4 * r];
    x[1][r] = q[4 * r + 1];
    x[2][r] = q[4 * r + 2];
    x[3][r] = q[4 * r + 3];
  }
  sincos_array(x[0], a.c1, a.s1, m);
  sincos_array(x[1], a.c2, a.s2, m);
  sincos_array(x[2], c3, s3, m);
  sincos_array(x[3], c4, s4, m);
  for (int r = 0; r < m; ++r) {
    a.c23[r] = a.c2[r] * c3[r] - a.s2[r] * s3[r];
    a.s23[r] = a.s2[r] * c3[r] + a.c2[r] * s3[r];
    a.c234[r] = a.c23[r] * c4[r] - a.s23[r] * s4[r];
    a.s234[r] = a.s23[r] * c4[r] + a.c23[r] * s4[r];
  }
}

// The kernels' block loop: each block's angles, then body(a, m, dst) writes Width numbers
// per row of the block to dst: straight into the output when it is not streamed, else
// into a buffer in L1 that is then streamed out (stream.hpp). Each block asks for the q of
// the block after next (prefetch_ahead, blocks.hpp). Returns the first row of q
// holding a non-finite number, or rows.
template <std::size_t Width, class Body>
CUKEKIN_INLINE std::size_t over_angle_blocks(const double* q, std::size_t rows, double* out,
                                             bool stream, const Body& body) {
  alignas(64) double buf[kBlock * Width];
  Angles a;
  std::size_t bad = rows;
  for (std::size_t lo = 0; lo < rows; lo += kBlock) {
    const int m = static_cast<int>(rows - lo < kBlock ? rows - lo : kBlock);
    const double* qb = q + 4 * lo;
    prefetch_ahead<kBlock>(qb, 4, rows - lo);
    if (!all_finite(qb, 4 * static_cast<std::size_t>(m)) && bad == rows)
      bad = lo + first_nonfinite_row(qb, static_cast<std::size_t>(m), 4);
    angles(qb, m, a);
    double* dst = out + Width * lo;
    if (!stream) {
      body(a, m, dst);
      continue;
    }
    body(a, m, buf);
    put(dst, buf, static_cast<std::size_t>(m) * Width, true);
  }
  stream_fence(stream);
  return bad;
}

// The Jacobians' rows from their columns (put_rows, blocks.hpp), but for the last 8 numbers
// of a row, (0, -c1, -c1, -c1, 1, 0, 0, 0) (J's last two rows, w_y and w_z): on the AVX-512
// path those are -c1 broadcast and merged with the constants (two operations a row)
// instead of a third 8 x 8 transpose (24 of the 72 shuffles each 8 rows). The numbers are
// moved, never computed: the same bits on every path.
CUKEKIN_INLINE void put_jacobian_rows(const double* const* cols, const double* c1, int m,
                                      double* o) {
#if defined(CUKEKIN_HAS_DISPATCH)
  if (simd::level() == simd::kAvx512) {
    typedef double V8 __attribute__((vector_size(64)));
    typedef long long M8 __attribute__((vector_size(64)));
    put_rows<kBlock>(cols, 16, m, o, 24);
    const V8 tail = {0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0};
    const M8 lanes = {0, -1, -1, -1, 0, 0, 0, 0};
    for (int r = 0; r < m; ++r) {
      const double n = -c1[r];  // cols[17..19]
      const V8 v = {n, n, n, n, n, n, n, n};
      const V8 row = (V8)(((M8)v & lanes) | (M8)tail);
      std::memcpy(o + 24 * r + 16, &row, sizeof row);
    }
    return;
  }
#endif
  (void)c1;
  put_rows<kBlock>(cols, 24, m, o, 24);
}

}  // namespace

// The transforms' and Jacobians' numbers are computed column by column (vector loops over
// the block's rows) and then written row by row (put_rows, common/blocks.hpp).
CUKEKIN_DISPATCH_RETURNING(std::size_t, cucumber_fk, (const CucumberGeometry& g, const double* q, std::size_t rows, double* out, bool stream),
                 (g, q, rows, out, stream)) {
  alignas(64) double cols[16][kBlock];
  for (int i = 0; i < kBlock; ++i) {  // the constant entries, once
    cols[9][i] = cols[12][i] = cols[13][i] = cols[14][i] = 0.0;
    cols[15][i] = 1.0;
  }
  const double* table[16];
  for (int k = 0; k < 16; ++k) table[k] = cols[k];
  return over_angle_blocks<16>(q, rows, out, stream, [&](const Angles& a, int m, double* o) CUKEKIN_LAMBDA_INLINE {
    for (int i = 0; i < m; ++i) {
      const double r = a.c2[i] * g.l2 + a.c23[i] * g.l3 + a.c234[i] * g.l4;
      const double z = a.s2[i] * g.l2 + a.s23[i] * g.l3 + a.s234[i] * g.l4 + g.l1;
      cols[0][i] = a.c1[i] * a.c234[i];
      cols[1][i] = -a.s1[i];
      cols[2][i] = -(a.c1[i] * a.s234[i]);
      cols[3][i] = a.c1[i] * r;
      cols[4][i] = a.s1[i] * a.c234[i];
      cols[5][i] = a.c1[i];
      cols[6][i] = -(a.s1[i] * a.s234[i]);
      cols[7][i] = a.s1[i] * r;
      cols[8][i] = a.s234[i];
      cols[10][i] = a.c234[i];
      cols[11][i] = z;
    }
    put_rows<kBlock>(table, 16, m, o, 16);
  });
}

CUKEKIN_DISPATCH_RETURNING(std::size_t, cucumber_position, (const CucumberGeometry& g, const double* q, std::size_t rows, double* out, bool stream),
                 (g, q, rows, out, stream)) {
  return over_angle_blocks<3>(q, rows, out, stream, [&](const Angles& a, int m, double* o) CUKEKIN_LAMBDA_INLINE {
    for (int i = 0; i < m; ++i) {
      const double r = a.c2[i] * g.l2 + a.c23[i] * g.l3 + a.c234[i] * g.l4;
      o[3 * i] = a.c1[i] * r;
      o[3 * i + 1] = a.s1[i] * r;
      o[3 * i + 2] = a.s2[i] * g.l2 + a.s23[i] * g.l3 + a.s234[i] * g.l4 + g.l1;
    }
  });
}

CUKEKIN_DISPATCH_RETURNING(std::size_t, cucumber_jacobian, (const CucumberGeometry& g, const double* q, std::size_t rows, double* out, bool stream),
                 (g, q, rows, out, stream)) {
  alignas(64) double cols[24][kBlock];  // (6, 4) row-major: column 4 r + c is J[r][c]
  for (int i = 0; i < kBlock; ++i) {  // the constant entries, once
    cols[8][i] = cols[12][i] = cols[16][i] = 0.0;
    cols[20][i] = 1.0;
    cols[21][i] = cols[22][i] = cols[23][i] = 0.0;
  }
  const double* table[24];
  for (int k = 0; k < 24; ++k) table[k] = cols[k];
  return over_angle_blocks<24>(q, rows, out, stream, [&](const Angles& a, int m, double* o) CUKEKIN_LAMBDA_INLINE {
    for (int i = 0; i < m; ++i) {
      const double rho4 = a.c234[i] * g.l4, h4 = a.s234[i] * g.l4;  // tool from the wrist
      const double rho3 = a.c23[i] * g.l3 + rho4, h3 = a.s23[i] * g.l3 + h4;  // from the elbow
      const double rho2 = a.c2[i] * g.l2 + rho3, h2 = a.s2[i] * g.l2 + h3;  // from the shoulder
      const double c1 = a.c1[i], s1 = a.s1[i];
      cols[0][i] = -(s1 * rho2);  // z0 x p = (-y, x, 0)
      cols[4][i] = c1 * rho2;
      const double rho[3] = {rho2, rho3, rho4}, h[3] = {h2, h3, h4};
      for (int k = 0; k < 3; ++k) {
        cols[1 + k][i] = -(c1 * h[k]);
        cols[5 + k][i] = -(s1 * h[k]);
        cols[9 + k][i] = rho[k];
        cols[13 + k][i] = s1;  // z1 = (s1, -c1, 0)
        cols[17 + k][i] = -c1;
      }
    }
    put_jacobian_rows(table, a.c1, m, o);
  });
}

}  // namespace cukekin

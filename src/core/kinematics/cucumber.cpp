#include "kinematics/cucumber.hpp"

#include "common/blocks.hpp"
#include "common/simd.hpp"
#include "common/sincos.hpp"

namespace cukekin {
namespace {

constexpr int kBlock = 64;  // rows per block: the block's columns stay in L1

struct Angles {
  double c1[kBlock], s1[kBlock], c2[kBlock], s2[kBlock];
  double c23[kBlock], s23[kBlock], c234[kBlock], s234[kBlock];
};

// Cosines and sines of the waist and of the partial sums q2, q2+q3, q2+q3+q4.
CUKEKIN_INLINE void angles(const double* q, int m, Angles& a) {
  double x[kBlock], c3[kBlock], s3[kBlock], c4[kBlock], s4[kBlock];
  for (int r = 0; r < m; ++r) x[r] = q[4 * r];
  sincos_array(x, a.c1, a.s1, m);
  for (int r = 0; r < m; ++r) x[r] = q[4 * r + 1];
  sincos_array(x, a.c2, a.s2, m);
  for (int r = 0; r < m; ++r) x[r] = q[4 * r + 2];
  sincos_array(x, c3, s3, m);
  for (int r = 0; r < m; ++r) x[r] = q[4 * r + 3];
  sincos_array(x, c4, s4, m);
  for (int r = 0; r < m; ++r) {
    a.c23[r] = a.c2[r] * c3[r] - a.s2[r] * s3[r];
    a.s23[r] = a.s2[r] * c3[r] + a.c2[r] * s3[r];
    a.c234[r] = a.c23[r] * c4[r] - a.s23[r] * s4[r];
    a.s234[r] = a.s23[r] * c4[r] + a.c23[r] * s4[r];
  }
}

// The kernels' block loop: each block's angles, then body(a, m, block) writes Width numbers
// per row of the block.
template <std::size_t Width, class Body>
CUKEKIN_INLINE void over_angle_blocks(const double* q, std::size_t rows, double* out, bool stream,
                                      const Body& body) {
  alignas(64) double buf[kBlock * Width];
  Angles a;
  over_blocks<kBlock>(rows, Width, buf, out, stream, [&](std::size_t lo, int m) CUKEKIN_LAMBDA_INLINE {
    angles(q + 4 * lo, m, a);
    body(a, m, buf);
  });
}

}  // namespace

CUKEKIN_DISPATCH(cucumber_fk, (const CucumberGeometry& g, const double* q, std::size_t rows, double* out, bool stream),
                 (g, q, rows, out, stream)) {
  over_angle_blocks<16>(q, rows, out, stream, [&](const Angles& a, int m, double* o) CUKEKIN_LAMBDA_INLINE {
    for (int i = 0; i < m; ++i) {
      const double r = a.c2[i] * g.l2 + a.c23[i] * g.l3 + a.c234[i] * g.l4;
      const double z = a.s2[i] * g.l2 + a.s23[i] * g.l3 + a.s234[i] * g.l4 + g.l1;
      double* t = o + 16 * i;
      t[0] = a.c1[i] * a.c234[i];
      t[1] = -a.s1[i];
      t[2] = -(a.c1[i] * a.s234[i]);
      t[3] = a.c1[i] * r;
      t[4] = a.s1[i] * a.c234[i];
      t[5] = a.c1[i];
      t[6] = -(a.s1[i] * a.s234[i]);
      t[7] = a.s1[i] * r;
      t[8] = a.s234[i];
      t[9] = 0.0;
      t[10] = a.c234[i];
      t[11] = z;
      t[12] = 0.0;
      t[13] = 0.0;
      t[14] = 0.0;
      t[15] = 1.0;
    }
  });
}

CUKEKIN_DISPATCH(cucumber_position, (const CucumberGeometry& g, const double* q, std::size_t rows, double* out, bool stream),
                 (g, q, rows, out, stream)) {
  over_angle_blocks<3>(q, rows, out, stream, [&](const Angles& a, int m, double* o) CUKEKIN_LAMBDA_INLINE {
    for (int i = 0; i < m; ++i) {
      const double r = a.c2[i] * g.l2 + a.c23[i] * g.l3 + a.c234[i] * g.l4;
      o[3 * i] = a.c1[i] * r;
      o[3 * i + 1] = a.s1[i] * r;
      o[3 * i + 2] = a.s2[i] * g.l2 + a.s23[i] * g.l3 + a.s234[i] * g.l4 + g.l1;
    }
  });
}

CUKEKIN_DISPATCH(cucumber_jacobian, (const CucumberGeometry& g, const double* q, std::size_t rows, double* out, bool stream),
                 (g, q, rows, out, stream)) {
  over_angle_blocks<24>(q, rows, out, stream, [&](const Angles& a, int m, double* o) CUKEKIN_LAMBDA_INLINE {
    for (int i = 0; i < m; ++i) {
      const double rho4 = a.c234[i] * g.l4, h4 = a.s234[i] * g.l4;  // tool from the wrist
      const double rho3 = a.c23[i] * g.l3 + rho4, h3 = a.s23[i] * g.l3 + h4;  // from the elbow
      const double rho2 = a.c2[i] * g.l2 + rho3, h2 = a.s2[i] * g.l2 + h3;  // from the shoulder
      const double c1 = a.c1[i], s1 = a.s1[i];
      double* j = o + 24 * i;  // (6, 4) row-major
      j[0] = -(s1 * rho2);  // z0 x p = (-y, x, 0)
      j[4] = c1 * rho2;
      j[8] = 0.0;
      j[12] = 0.0;
      j[16] = 0.0;
      j[20] = 1.0;
      const double rho[3] = {rho2, rho3, rho4}, h[3] = {h2, h3, h4};
      for (int k = 0; k < 3; ++k) {
        j[1 + k] = -(c1 * h[k]);
        j[5 + k] = -(s1 * h[k]);
        j[9 + k] = rho[k];
        j[13 + k] = s1;  // z1 = (s1, -c1, 0)
        j[17 + k] = -c1;
        j[21 + k] = 0.0;
      }
    }
  });
}

}  // namespace cukekin

// The fused FK + sphere kernel (fused.hpp): lanes across configurations.
#include "collision/fused.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "common/simd.hpp"
#include "common/sincos.hpp"

namespace cukekin::col {

namespace {

// A lambda the compiler must inline (called from two places: the pair the last hit came
// from, and the loop over every pair).
#if defined(__GNUC__)
#define CUKEKIN_LAMBDA_INLINE __attribute__((always_inline))
#else
#define CUKEKIN_LAMBDA_INLINE
#endif

// [m] as spheres.hpp's kBallSlack (that header pulls in coal: this file stays free of it).
constexpr double kSlack = 1e-9;
constexpr double kHuge = 1e300;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::int32_t kMeshKind = 4;  // checker.hpp's SHAPE_MESH

// Near (not proven apart) unless d > limit: NaN is near, so a non-finite row is never
// proven free.
CUKEKIN_INLINE bool near(double d, double limit) { return !(d > limit); }

// d[l]: a lower bound [m] on the signed distance from point (x, y, z)[l] to obstacle o (< 0
// inside): spheres.cpp's distance_below, lane by lane.
template <std::size_t L>
CUKEKIN_INLINE void below(const FusedObstacle& o, const double* x, const double* y,
                          const double* z, double* d) {
  if (o.kind == 4) {  // a mesh: its outer capsule, in the base frame
    for (std::size_t l = 0; l < L; ++l) {
      const double u = x[l] - o.center[0], v = y[l] - o.center[1], w = z[l] - o.center[2];
      double a = u * o.axis[0] + v * o.axis[1] + w * o.axis[2];
      a = std::min(std::max(a, -o.half), o.half);
      const double du = u - a * o.axis[0], dv = v - a * o.axis[1], dw = w - a * o.axis[2];
      d[l] = std::sqrt(du * du + dv * dv + dw * dw) - o.radius;
    }
    return;
  }
  double lx[L], ly[L], lz[L];  // in the obstacle's frame
  for (std::size_t l = 0; l < L; ++l) {
    const double u = x[l] - o.t[0], v = y[l] - o.t[1], w = z[l] - o.t[2];
    lx[l] = o.rt[0] * u + o.rt[1] * v + o.rt[2] * w;
    ly[l] = o.rt[3] * u + o.rt[4] * v + o.rt[5] * w;
    lz[l] = o.rt[6] * u + o.rt[7] * v + o.rt[8] * w;
  }
  switch (o.kind) {
    case 0:  // sphere
      for (std::size_t l = 0; l < L; ++l)
        d[l] = std::sqrt(lx[l] * lx[l] + ly[l] * ly[l] + lz[l] * lz[l]) - o.p[0];
      return;
    case 1: {  // box: full sides p; signed inside (spheres.cpp: negative margins)
      const double hx = 0.5 * o.p[0], hy = 0.5 * o.p[1], hz = 0.5 * o.p[2];
      for (std::size_t l = 0; l < L; ++l) {
        const double ex = std::fabs(lx[l]) - hx, ey = std::fabs(ly[l]) - hy,
                     ez = std::fabs(lz[l]) - hz;
        const double u = std::max(ex, 0.0), v = std::max(ey, 0.0), w = std::max(ez, 0.0);
        d[l] = std::sqrt(u * u + v * v + w * w) + std::min(std::max(std::max(ex, ey), ez), 0.0);
      }
      return;
    }
    case 2: {  // capsule: radius, length along z
      const double h = 0.5 * o.p[1];
      for (std::size_t l = 0; l < L; ++l) {
        const double w = lz[l] - std::min(std::max(lz[l], -h), h);
        d[l] = std::sqrt(lx[l] * lx[l] + ly[l] * ly[l] + w * w) - o.p[0];
      }
      return;
    }
    default: {  // cylinder: radius, length along z; signed inside
      const double h = 0.5 * o.p[1];
      for (std::size_t l = 0; l < L; ++l) {
        const double radial = std::sqrt(lx[l] * lx[l] + ly[l] * ly[l]) - o.p[0];
        const double axial = std::fabs(lz[l]) - h;
        const double u = std::max(radial, 0.0), w = std::max(axial, 0.0);
        d[l] = std::sqrt(u * u + w * w) + std::min(std::max(radial, axial), 0.0);
      }
      return;
    }
  }
}

// d[l]: a lower bound [m] on the distance from point (x, y, z)[l] to the arm primitive of
// kind `kind`, sizes p, placed by W (12 x L: r row-major, then t) in lane l: below's
// formulas in the shape's frame, x = r^T (point - t).
template <std::size_t L>
CUKEKIN_INLINE void solid_below(std::int32_t kind, const double* p, const double* W,
                                const double* x, const double* y, const double* z, double* d) {
  double lx[L], ly[L], lz[L];
  for (std::size_t l = 0; l < L; ++l) {
    const double u = x[l] - W[9 * L + l], v = y[l] - W[10 * L + l], w = z[l] - W[11 * L + l];
    lx[l] = W[l] * u + W[3 * L + l] * v + W[6 * L + l] * w;
    ly[l] = W[L + l] * u + W[4 * L + l] * v + W[7 * L + l] * w;
    lz[l] = W[2 * L + l] * u + W[5 * L + l] * v + W[8 * L + l] * w;
  }
  switch (kind) {
    case 0:  // sphere
      for (std::size_t l = 0; l < L; ++l)
        d[l] = std::sqrt(lx[l] * lx[l] + ly[l] * ly[l] + lz[l] * lz[l]) - p[0];
      return;
    case 1: {  // box: full sides p
      const double hx = 0.5 * p[0], hy = 0.5 * p[1], hz = 0.5 * p[2];
      for (std::size_t l = 0; l < L; ++l) {
        const double u = std::max(std::fabs(lx[l]) - hx, 0.0);
        const double v = std::max(std::fabs(ly[l]) - hy, 0.0);
        const double w = std::max(std::fabs(lz[l]) - hz, 0.0);
        d[l] = std::sqrt(u * u + v * v + w * w);
      }
      return;
    }
    case 2: {  // capsule: radius, length along z
      const double h = 0.5 * p[1];
      for (std::size_t l = 0; l < L; ++l) {
        const double w = lz[l] - std::min(std::max(lz[l], -h), h);
        d[l] = std::sqrt(lx[l] * lx[l] + ly[l] * ly[l] + w * w) - p[0];
      }
      return;
    }
    default: {  // cylinder: radius, length along z
      const double h = 0.5 * p[1];
      for (std::size_t l = 0; l < L; ++l) {
        const double radial = std::max(std::sqrt(lx[l] * lx[l] + ly[l] * ly[l]) - p[0], 0.0);
        const double axial = std::max(std::fabs(lz[l]) - h, 0.0);
        d[l] = std::sqrt(radial * radial + axial * axial);
      }
      return;
    }
  }
}

// out = the placed point c (shape frame) of the placements W (12 x L: r row-major, p).
template <std::size_t L>
CUKEKIN_INLINE void place(const double* W, const double* c, double* out) {
  for (std::size_t r = 0; r < 3; ++r)
    for (std::size_t l = 0; l < L; ++l)
      out[r * L + l] = W[(3 * r) * L + l] * c[0] + W[(3 * r + 1) * L + l] * c[1] +
                       W[(3 * r + 2) * L + l] * c[2] + W[(9 + r) * L + l];
}

// A = P * (r, p): both 12 x L placements, (r, p) the same in every lane.
template <std::size_t L>
CUKEKIN_INLINE void compose(const double* P, const double* r, const double* p, double* A) {
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t c = 0; c < 3; ++c)
      for (std::size_t l = 0; l < L; ++l)
        A[(3 * i + c) * L + l] = P[(3 * i) * L + l] * r[c] + P[(3 * i + 1) * L + l] * r[3 + c] +
                                 P[(3 * i + 2) * L + l] * r[6 + c];
    for (std::size_t l = 0; l < L; ++l)
      A[(9 + i) * L + l] = P[(3 * i) * L + l] * p[0] + P[(3 * i + 1) * L + l] * p[1] +
                           P[(3 * i + 2) * L + l] * p[2] + P[(9 + i) * L + l];
  }
}

// The joints' placements (12 x L each) of the lanes' configurations.
template <std::size_t L>
CUKEKIN_INLINE void kinematics(const Fused& f, const double* q, std::size_t n, double* T) {
  for (std::size_t k = 0; k < 12; ++k)
    for (std::size_t l = 0; l < L; ++l) T[k * L + l] = (k == 0 || k == 4 || k == 8) ? 1.0 : 0.0;
  for (std::size_t j = 1; j < f.joints.size(); ++j) {
    const FusedJoint& J = f.joints[j];
    double* A = T + j * 12 * L;
    compose<L>(T + J.parent * 12 * L, J.r, J.p, A);
    double x[L], c[L], s[L];
    for (std::size_t l = 0; l < L; ++l)
      x[l] = J.scaling * q[std::min(l, n - 1) * f.nq + J.iq] + J.offset;
    const double a0 = J.axis[0], a1 = J.axis[1], a2 = J.axis[2];
    if (J.motion == FusedMotion::kPrismatic) {
      for (std::size_t i = 0; i < 3; ++i)
        for (std::size_t l = 0; l < L; ++l)
          A[(9 + i) * L + l] += A[(3 * i) * L + l] * (a0 * x[l]) +
                                A[(3 * i + 1) * L + l] * (a1 * x[l]) +
                                A[(3 * i + 2) * L + l] * (a2 * x[l]);
      continue;
    }
    if (J.motion == FusedMotion::kUnbounded) {
      for (std::size_t l = 0; l < L; ++l) {
        c[l] = q[std::min(l, n - 1) * f.nq + J.iq];
        s[l] = q[std::min(l, n - 1) * f.nq + J.iq + 1];
      }
    } else {
      sincos_array(x, c, s, static_cast<int>(L));
    }
    if (J.unit >= 0) {
      // About a frame axis e_k: Rot turns e_i to c e_i + s e_j and e_j to c e_j - s e_i
      // ((k, i, j) cyclic), so A.r * Rot changes two columns, four products a row. Rot is
      // then Pinocchio's own (JointModelRZ's) entry for entry; the general form below
      // rounds c + (1 - c) and adds 0 * v terms, so its last bits may differ (both are
      // within the balls' slack, and every SIMD path computes the same form).
      const auto k = static_cast<std::size_t>(J.unit);
      const std::size_t i = (k + 1) % 3, jj = (k + 2) % 3;
      for (std::size_t row = 0; row < 3; ++row) {
        double* ci = A + (3 * row + i) * L;
        double* cj = A + (3 * row + jj) * L;
        for (std::size_t l = 0; l < L; ++l) {
          const double a = ci[l], b = cj[l];
          ci[l] = a * c[l] + b * s[l];
          cj[l] = b * c[l] - a * s[l];
        }
      }
      continue;
    }
    // Rot(a, c, s) = c I + s [a]x + (1 - c) a a^T, then A.r = A.r * Rot.
    double m[9][L];
    for (std::size_t l = 0; l < L; ++l) {
      const double v = 1.0 - c[l];
      m[0][l] = c[l] + v * a0 * a0;
      m[1][l] = v * a0 * a1 - s[l] * a2;
      m[2][l] = v * a0 * a2 + s[l] * a1;
      m[3][l] = v * a1 * a0 + s[l] * a2;
      m[4][l] = c[l] + v * a1 * a1;
      m[5][l] = v * a1 * a2 - s[l] * a0;
      m[6][l] = v * a2 * a0 - s[l] * a1;
      m[7][l] = v * a2 * a1 + s[l] * a0;
      m[8][l] = c[l] + v * a2 * a2;
    }
    for (std::size_t i = 0; i < 3; ++i) {
      double row[3][L];
      for (std::size_t k = 0; k < 3; ++k)
        for (std::size_t l = 0; l < L; ++l) row[k][l] = A[(3 * i + k) * L + l];
      for (std::size_t k = 0; k < 3; ++k)
        for (std::size_t l = 0; l < L; ++l)
          A[(3 * i + k) * L + l] =
              row[0][l] * m[k][l] + row[1][l] * m[3 + k][l] + row[2][l] * m[6 + k][l];
    }
  }
}

template <std::size_t L>
CUKEKIN_INLINE bool all_set(const std::uint8_t* u) {
  int all = 1;
  for (std::size_t l = 0; l < L; ++l) all &= u[l];
  return all != 0;
}

// Whether some lane not yet undecided is near: near[l] & !u[l].
template <std::size_t L>
CUKEKIN_INLINE bool any_open(const std::uint8_t* nearby, const std::uint8_t* u) {
  int any = 0;
  for (std::size_t l = 0; l < L; ++l) any |= nearby[l] & (1 - u[l]);
  return any != 0;
}

// Whether every open lane that is near already has a fine ball near (nothing left to learn).
template <std::size_t L>
CUKEKIN_INLINE bool settled(const std::uint8_t* nearby, const std::uint8_t* fine_near,
                            const std::uint8_t* u) {
  int open = 0;
  for (std::size_t l = 0; l < L; ++l) open |= nearby[l] & (1 - u[l]) & (1 - fine_near[l]);
  return open == 0;
}

// (lx, ly, lz)[l]: the points (x, y, z)[l] in scene primitive o's frame, x = rt (p - t).
template <std::size_t L>
CUKEKIN_INLINE void to_frame(const FusedObstacle& o, const double* x, const double* y,
                             const double* z, double* lx, double* ly, double* lz) {
  for (std::size_t l = 0; l < L; ++l) {
    const double u = x[l] - o.t[0], v = y[l] - o.t[1], w = z[l] - o.t[2];
    lx[l] = o.rt[0] * u + o.rt[1] * v + o.rt[2] * w;
    ly[l] = o.rt[3] * u + o.rt[4] * v + o.rt[5] * w;
    lz[l] = o.rt[6] * u + o.rt[7] * v + o.rt[8] * w;
  }
}

// d[l]: the signed distance [m] from (lx, ly, lz)[l] (in the primitive's frame) to the
// level set {sd <= s[l]} of a primitive of kind `kind` and sizes p, its signed distance
// function sd: the primitive grown by s (s > 0) or shrunk by -s. Exact to rounding (a
// sphere or capsule shrinks to a smaller one, a box or cylinder to one of smaller sides);
// +inf where the set is empty or s is NaN (no hit can come of it).
template <std::size_t L>
CUKEKIN_INLINE void level_distance(std::int32_t kind, const double* p, const double* s,
                                   const double* lx, const double* ly, const double* lz,
                                   double* d) {
  switch (kind) {
    case 0:  // sphere
      for (std::size_t l = 0; l < L; ++l) {
        const double r = p[0] + s[l];
        const double v = std::sqrt(lx[l] * lx[l] + ly[l] * ly[l] + lz[l] * lz[l]) - r;
        d[l] = r > 0 ? v : kInf;
      }
      return;
    case 1:  // box: full sides p
      for (std::size_t l = 0; l < L; ++l) {
        const double e = std::min(s[l], 0.0), g = std::max(s[l], 0.0);
        const double hx = 0.5 * p[0] + e, hy = 0.5 * p[1] + e, hz = 0.5 * p[2] + e;
        const double ex = std::fabs(lx[l]) - hx, ey = std::fabs(ly[l]) - hy,
                     ez = std::fabs(lz[l]) - hz;
        const double u = std::max(ex, 0.0), v = std::max(ey, 0.0), w = std::max(ez, 0.0);
        const double sd =
            std::sqrt(u * u + v * v + w * w) + std::min(std::max(std::max(ex, ey), ez), 0.0) - g;
        d[l] = std::min(std::min(hx, hy), hz) > 0 ? sd : kInf;
      }
      return;
    case 2:  // capsule: radius, length along z
      for (std::size_t l = 0; l < L; ++l) {
        const double h = 0.5 * p[1], r = p[0] + s[l];
        const double w = lz[l] - std::min(std::max(lz[l], -h), h);
        const double v = std::sqrt(lx[l] * lx[l] + ly[l] * ly[l] + w * w) - r;
        d[l] = r > 0 ? v : kInf;
      }
      return;
    default:  // cylinder: radius, length along z
      for (std::size_t l = 0; l < L; ++l) {
        const double e = std::min(s[l], 0.0), g = std::max(s[l], 0.0);
        const double r = p[0] + e, h = 0.5 * p[1] + e;
        const double radial = std::sqrt(lx[l] * lx[l] + ly[l] * ly[l]) - r;
        const double axial = std::fabs(lz[l]) - h;
        const double u = std::max(radial, 0.0), w = std::max(axial, 0.0);
        const double sd = std::sqrt(u * u + w * w) + std::min(std::max(radial, axial), 0.0) - g;
        d[l] = std::min(r, h) > 0 ? sd : kInf;
      }
      return;
  }
}

// Whether the level set {sd <= s} of a primitive (kind, sizes p; rt: the base-to-its-frame
// rotation, row-major; t: its centre [m]) reaches beyond the box [lo, hi] of a mesh placed
// at rotation r (mesh to base, row-major) and origin o: it then holds a point outside the
// mesh, where the winding number is 0. Its support along each of the mesh's axes, exact.
// One lane (only the lanes about to be proven colliding ask).
inline bool reaches_out(std::int32_t kind, const double* p, double s, const double* rt,
                        const double* t, const double* r, const double* o, const double* lo,
                        const double* hi) {
  const double e = std::min(s, 0.0), g = std::max(s, 0.0);
  for (int k = 0; k < 3; ++k) {
    double m[3];  // the primitive's axes along the mesh's axis k
    for (int i = 0; i < 3; ++i)
      m[i] = rt[3 * i] * r[k] + rt[3 * i + 1] * r[3 + k] + rt[3 * i + 2] * r[6 + k];
    const double centre = r[k] * (t[0] - o[0]) + r[3 + k] * (t[1] - o[1]) + r[6 + k] * (t[2] - o[2]);
    double support;
    switch (kind) {
      case 0:
        support = p[0] + s;
        break;
      case 1:
        support = (0.5 * p[0] + e) * std::fabs(m[0]) + (0.5 * p[1] + e) * std::fabs(m[1]) +
                  (0.5 * p[2] + e) * std::fabs(m[2]) + g;
        break;
      case 2:
        support = 0.5 * p[1] * std::fabs(m[2]) + p[0] + s;
        break;
      default:
        support = (0.5 * p[1] + e) * std::fabs(m[2]) +
                  (p[0] + e) * std::sqrt(std::max(0.0, 1.0 - m[2] * m[2])) + g;
        break;
    }
    if (centre + support > hi[k] + kSlack || centre - support < lo[k] - kSlack) return true;
  }
  return false;
}

// Lane l's rotation (row-major) and translation of the placements W (12 x L).
template <std::size_t L>
CUKEKIN_INLINE void lane_of(const double* W, std::size_t l, double* r, double* t) {
  for (std::size_t k = 0; k < 9; ++k) r[k] = W[k * L + l];
  for (std::size_t k = 0; k < 3; ++k) t[k] = W[(9 + k) * L + l];
}

// What a block places, on demand (each once a block: marked with s.block). Balls are in
// their joints' frames (fused_of), so the joint's placement places them; a shape's own
// placement (its solid's, 12 x L) is composed only for the lanes' primitive tests.
template <std::size_t L>
struct Lanes {
  const Fused& f;
  FusedScratch& s;
  const double* joint(std::size_t g) const { return s.joints.data() + f.shapes[g].joint * 12 * L; }
  // Shape g's placement (12 x L: r row-major, then t).
  const double* placement(std::size_t g) {
    double* W = s.shapes.data() + g * 12 * L;
    if (s.shape_placed[g] != s.block) {
      compose<L>(joint(g), f.shapes[g].r, f.shapes[g].p, W);
      s.shape_placed[g] = s.block;
    }
    return W;
  }
  // Shape g's coarse balls placed (3 x L each, in s.coarse at the ball's index).
  const double* coarse(std::size_t g) {
    const FusedShape& shape = f.shapes[g];
    if (s.coarse_placed[g] != s.block) {
      const double* T = joint(g);
      for (std::size_t i = shape.coarse_first; i < shape.coarse_end; ++i)
        place<L>(T, &f.coarse[4 * i], s.coarse.data() + i * 3 * L);
      s.coarse_placed[g] = s.block;
    }
    return s.coarse.data();
  }
  // Coarse ball i's (of shape g) fine balls placed.
  const double* fine(std::size_t g, std::size_t i) {
    if (s.fine_placed[i] != s.block) {
      const double* T = joint(g);
      for (std::size_t j = f.fine_first[i]; j < f.fine_first[i + 1]; ++j)
        place<L>(T, &f.fine[4 * j], s.fine.data() + j * 3 * L);
      s.fine_placed[i] = s.block;
    }
    return s.fine.data();
  }
  // Shape g's inner balls placed.
  const double* inner(std::size_t g) {
    const FusedShape& shape = f.shapes[g];
    if (s.inner_placed[g] != s.block) {
      const double* T = joint(g);
      for (std::size_t i = shape.inner_first; i < shape.inner_end; ++i)
        place<L>(T, &f.inner[4 * i], s.inner.data() + i * 3 * L);
      s.inner_placed[g] = s.block;
    }
    return s.inner.data();
  }
};

// kLeaf: the second pass over the lanes the first left open (verdict: the first pass's,
// in and out): the same block (its kinematics and placements kept), the leaves and the
// witnesses, no inner balls.
template <std::size_t L, bool kLeaf>
CUKEKIN_INLINE void lanes_body(const Fused& f, FusedScratch& s, const double* q, std::size_t n,
                               double margin, bool self, const double* extra, bool first,
                               bool record, std::uint8_t* verdict) {
  // u[l]: lane l is not proven free; h[l]: proven colliding (then u[l] too); far[l]: a shape
  // placed beyond kFarPlaced (never proven either way).
  std::uint8_t u[L], h[L], far[L];
  for (std::size_t l = 0; l < L; ++l) u[l] = h[l] = far[l] = 0;
  if constexpr (!kLeaf) {
    kinematics<L>(f, q, n, s.joints.data());
    if (++s.block == 0) {  // wrapped: no mark may survive from 2^32 blocks ago
      for (auto* v : {&s.shape_placed, &s.coarse_placed, &s.fine_placed, &s.inner_placed})
        std::fill(v->begin(), v->end(), 0);
      s.block = 1;
    }
  }
  Lanes<L> lanes{f, s};
  const std::size_t shapes = f.shapes.size(), width = shapes + f.pair_a.size();
  for (std::size_t g = 0; g < shapes; ++g) {
    const FusedShape& shape = f.shapes[g];
    double* b = s.bound.data() + g * 3 * L;
    place<L>(lanes.joint(g), shape.center, b);
    for (std::size_t k = 0; k < 3; ++k)
      for (std::size_t l = 0; l < L; ++l) far[l] |= !(std::fabs(b[k * L + l]) <= kFarPlaced);
  }
  for (std::size_t l = 0; l < L; ++l) u[l] = far[l];
  // x[l]: lane l needs no more work: hit, or (an edge's rows, `first`) after a hit lane:
  // the edge's first row not free is no later, so those lanes are left open.
  std::uint8_t x[L];
  for (std::size_t l = 0; l < L; ++l) x[l] = 0;
  // With `record`, each pair is refined in every lane still to decide, also where an earlier
  // pair left the lane open (without it those lanes skip the pair's balls: open already),
  // and the pairs left open are noted per lane (FusedScratch::open_codes). u, and so every
  // verdict, is the same either way: a lane's tests of a pair read only its own bits, and
  // the other lanes only end a loop early once nothing is left in them to learn.
  std::uint8_t saved[L], pair_open[L];
  if (record)
    for (std::size_t l = 0; l < L; ++l) s.open_count[l] = 0;
  const std::uint32_t cap = s.open_cap;
  const auto begin_pair = [&]() {
    if (!record) return;
    for (std::size_t l = 0; l < L; ++l) {
      saved[l] = u[l];
      u[l] = x[l] | far[l];
    }
  };
  // The lanes the pair (code: FusedScratch::open_codes') left open: noted, open, and in
  // pair_open. Only there can the pair's inner balls prove a hit (they lie inside a shape
  // its balls hold, and a hit reaches kInnerDepth past the margin: such a pair is never
  // proven apart), so with `record` only those lanes are searched for one.
  const auto end_pair = [&](std::size_t code) {
    if (!record) return;
    for (std::size_t l = 0; l < L; ++l) {
      const std::uint8_t open = u[l] & (1 - (x[l] | far[l]));
      u[l] = saved[l] | open;
      pair_open[l] = open;
      if (!open) continue;
      std::uint32_t& c = s.open_count[l];
      if (c < cap) s.open_codes[l * cap + c] = static_cast<std::uint32_t>(code);
      if (c <= cap) ++c;  // past the cap: the whole row (kOpenAll below)
    }
  };
  // The second pass: the lanes the first decided (and, on an edge, those after its first
  // hit, and the copies of row n - 1 past n) need no more work.
  std::uint8_t decided[L];
  if constexpr (kLeaf) {
    bool after = false;
    for (std::size_t l = 0; l < L; ++l) {
      decided[l] = l >= n || after || verdict[l] != kFusedOpen || far[l];
      after |= first && l < n && verdict[l] == kFusedHit;
      if (decided[l]) u[l] = x[l] = 1;
    }
  }
  const auto settle = [&]() {
    bool after = false;
    for (std::size_t l = 0; l < L; ++l) {
      if (after) u[l] = x[l] = 1;
      x[l] |= h[l];
      after |= first && h[l];
    }
  };
  // A negative margin (a penetration depth, on primitives) counts as 0: a shape's
  // penetration is not bounded by its balls' (each may need a different way out), while
  // balls apart do prove it apart. std::max keeps a NaN margin (never apart).
  // Without per-row margins (extra) every column's limits are the same: computed once.
  const bool uniform = extra == nullptr;
  double limit_all[L], level_all[L];
  for (std::size_t l = 0; l < L; ++l) {
    limit_all[l] = std::max(margin, 0.0) + kSlack;
    level_all[l] = margin - kInnerDepth;
  }
  const auto limit_of = [&](std::size_t column, double* limit) {
    if (uniform) {
      std::copy(limit_all, limit_all + L, limit);
      return;
    }
    for (std::size_t l = 0; l < L; ++l)
      limit[l] = std::max(margin + extra[std::min(l, n - 1) * width + column], 0.0) + kSlack;
  };
  // An inner ball proves a hit where it meets the level set {sd <= margin - kInnerDepth}
  // of the other shape: signed margins, a penetration bounded below (the ball lies inside).
  const auto level_of = [&](std::size_t column, double* level) {
    if (uniform) {
      std::copy(level_all, level_all + L, level);
      return;
    }
    for (std::size_t l = 0; l < L; ++l)
      level[l] = margin + extra[std::min(l, n - 1) * width + column] - kInnerDepth;
  };
  double limit[L], level[L], d[L];
  std::uint8_t nearby[L], fine_near[L], near_bound[L], want[L], hit[L], coarse_near[L];
  // leaf_near[l]: a fine ball near in lane l (its leaves to test); leaves_near[l]: one of
  // its leaves near.
  std::uint8_t leaf_near[L], leaves_near[L];
  double leaf_at[3 * L];  // a leaf placed (3 x L): leaves are placed where tested, never kept
  // The lanes an inner ball may still prove colliding: near, not free, not yet hit.
  const auto hunt = [&](const std::uint8_t* near_lanes) {
    int any = 0;
    for (std::size_t l = 0; l < L; ++l) {
      want[l] = near_lanes[l] & u[l] & (1 - x[l]) & (1 - far[l]);
      any |= want[l];
    }
    return any != 0;
  };
  // reach[l]: lane l's other shape may meet the inner balls of `shape`: near (near_lanes)
  // and, centre[l] being its distance bound from the shape's centre, within inner_reach of it
  // past the level (a NaN: may).
  std::uint8_t reach[L];
  double centre[L];  // the distance bound of the other shape from the shape's centre
  const auto reach_of = [&](const FusedShape& shape, const std::uint8_t* near_lanes,
                            std::uint8_t* out) {
    for (std::size_t l = 0; l < L; ++l)
      out[l] =
          near_lanes[l] & (centre[l] >= shape.inner_reach + std::max(level[l], 0.0) ? 0 : 1);
  };
  // Whether a lane near the pair is open after its outer test (else nothing to search:
  // a block of free rows never computes more than this).
  const auto open_near = [&](const std::uint8_t* near_lanes) {
    int any = 0;
    for (std::size_t l = 0; l < L; ++l) any |= near_lanes[l] & u[l] & (1 - x[l]) & (1 - far[l]);
    return any != 0;
  };
  // Whether every lane that `want`s has a hit (nothing left to learn from more balls).
  const auto all_hit = [&]() {
    int open = 0;
    for (std::size_t l = 0; l < L; ++l) open |= want[l] & (1 - hit[l]);
    return open == 0;
  };
  // The box [m] about each shape's bounding balls over the lanes (lo, hi: 3 each), and
  // the largest limit of a column: boxes apart by more than it on an axis are apart in
  // every lane (NaN limits: +inf, nothing skipped).
  auto& boxes = s.boxes;
  for (std::size_t g = 0; g < shapes; ++g) {
    const double* b = s.bound.data() + g * 3 * L;
    const double r = f.shapes[g].radius;
    bool any_nan = false;
    for (std::size_t k = 0; k < 3; ++k) {
      double lo = b[k * L], hi = b[k * L];
      for (std::size_t l = 1; l < L; ++l) {
        lo = std::min(lo, b[k * L + l]);
        hi = std::max(hi, b[k * L + l]);
      }
      for (std::size_t l = 0; l < L; ++l) any_nan |= !(b[k * L + l] == b[k * L + l]);
      s.centres[6 * g + k] = lo;
      s.centres[6 * g + 3 + k] = hi;
      // A NaN centre: a box that meets everything.
      const bool nan = !(lo == lo) || !(hi == hi);
      boxes[6 * g + k] = nan ? -kHuge : lo - r;
      boxes[6 * g + 3 + k] = nan ? kHuge : hi + r;
    }
    s.centres_nan[g] = any_nan;
  }
  const auto largest = [&](const double* limits) {
    double most = limits[0];
    bool nan = false;
    for (std::size_t l = 0; l < L; ++l) {
      most = std::max(most, limits[l]);
      nan |= !(limits[l] == limits[l]);
    }
    return nan ? kHuge : most;
  };
  const double grow_all = largest(limit_all);
  // The largest limit of the column just read by limit_of.
  const auto grow_of = [&](const double* limits) { return uniform ? grow_all : largest(limits); };
  const auto apart_boxes = [](const double* alo, const double* ahi, const double* blo,
                              const double* bhi, double grow) {
    return alo[0] - grow > bhi[0] || blo[0] - grow > ahi[0] || alo[1] - grow > bhi[1] ||
           blo[1] - grow > ahi[1] || alo[2] - grow > bhi[2] || blo[2] - grow > ahi[2];
  };
  // leaves_near[l]: a leaf of fine ball j (its shape's joint placed by T) near by `test`
  // (test(ball, radius, out): out[l], the placed ball near in lane l), for the lanes of
  // `mask` (a fine ball near, lane not yet open): its twigs first, then the leaves of the
  // near ones, until every lane of the mask has one.
  const auto leaves_of = [&](const double* T, std::size_t j, const std::uint8_t* mask,
                             const auto& test) {
    std::uint8_t twig_near[L], one[L];
    for (std::size_t l = 0; l < L; ++l) leaves_near[l] = 0;
    for (std::size_t t = f.twig_first[j]; t < f.twig_first[j + 1]; ++t) {
      place<L>(T, &f.twig[4 * t], leaf_at);
      test(leaf_at, f.twig[4 * t + 3], twig_near);
      for (std::size_t l = 0; l < L; ++l) twig_near[l] &= mask[l] & (1 - leaves_near[l]);
      if (!any_open<L>(twig_near, u)) continue;
      for (std::size_t k = f.twig_leaf[t]; k < f.twig_leaf[t + 1]; ++k) {
        place<L>(T, &f.leaf[4 * k], leaf_at);
        test(leaf_at, f.leaf[4 * k + 3], one);
        for (std::size_t l = 0; l < L; ++l) leaves_near[l] |= one[l] & twig_near[l];
        if (settled<L>(twig_near, leaves_near, u)) break;
      }
      if (settled<L>(mask, leaves_near, u)) break;
    }
  };
  // Shape g's coarse and fine balls against scene shape o: u[l] for the lanes they leave
  // near, of those its bounding ball left near (near_bound: the others are proven apart).
  const auto scene_free = [&](std::size_t g, const FusedObstacle& o, bool leaves) {
    const FusedShape& shape = f.shapes[g];
    const double* coarse = lanes.coarse(g);
    for (std::size_t i = shape.coarse_first; i < shape.coarse_end; ++i) {
      const double* c = coarse + i * 3 * L;
      below<L>(o, c, c + L, c + 2 * L, d);
      for (std::size_t l = 0; l < L; ++l)
        nearby[l] = near(d[l] - f.coarse[4 * i + 3], limit[l]) & near_bound[l];
      if (!any_open<L>(nearby, u)) continue;
      const double* fine = lanes.fine(g, i);
      for (std::size_t l = 0; l < L; ++l) fine_near[l] = 0;
      for (std::size_t j = f.fine_first[i]; j < f.fine_first[i + 1]; ++j) {
        const double* e = fine + j * 3 * L;
        below<L>(o, e, e + L, e + 2 * L, d);
        for (std::size_t l = 0; l < L; ++l)
          leaf_near[l] = near(d[l] - f.fine[4 * j + 3], limit[l]) & nearby[l];
        if (!leaves) {
          for (std::size_t l = 0; l < L; ++l) fine_near[l] |= leaf_near[l];
        } else if (any_open<L>(leaf_near, u)) {
          // The fine ball is near: its leaves, which hold its part, decide it.
          leaves_of(lanes.joint(g), j, leaf_near,
                    [&](const double* c, double radius, std::uint8_t* out) {
                      below<L>(o, c, c + L, c + 2 * L, d);
                      for (std::size_t l = 0; l < L; ++l) out[l] = near(d[l] - radius, limit[l]);
                    });
          for (std::size_t l = 0; l < L; ++l) fine_near[l] |= leaf_near[l] & leaves_near[l];
        }
        if (settled<L>(nearby, fine_near, u)) break;
      }
      for (std::size_t l = 0; l < L; ++l) u[l] |= nearby[l] & fine_near[l];
      if (all_set<L>(u)) return;
    }
  };
  // Mesh g's witnesses against scene primitive o, for the lanes that `want`: h[l]. A ball
  // whose centre's lower bound less its radius is not below the level holds no witness
  // that is (the signed distance is 1-Lipschitz), so only the leaves that reach into the
  // level set {sd <= margin - kInnerDepth} have their witnesses tested.
  const auto scene_witness = [&](std::size_t g, const FusedObstacle& o) {
    const FusedShape& shape = f.shapes[g];
    level_of(g, level);
    const double* coarse = lanes.coarse(g);
    const double* T = lanes.joint(g);
    double lx[L], ly[L], lz[L];
    std::uint8_t in_coarse[L], in_fine[L], in_twig[L], in_leaf[L];
    for (std::size_t l = 0; l < L; ++l) hit[l] = 0;
    const auto reaches = [&](const double* c, double radius, const std::uint8_t* mask,
                             std::uint8_t* out) {
      below<L>(o, c, c + L, c + 2 * L, d);
      int any = 0;
      for (std::size_t l = 0; l < L; ++l) {
        out[l] = mask[l] & (1 - hit[l]) & (d[l] - radius >= level[l] ? 0 : 1);
        any |= out[l];
      }
      return any != 0;
    };
    for (std::size_t i = shape.coarse_first; i < shape.coarse_end && !all_hit(); ++i) {
      if (!reaches(coarse + i * 3 * L, f.coarse[4 * i + 3], want, in_coarse)) continue;
      const double* fine = lanes.fine(g, i);
      for (std::size_t j = f.fine_first[i]; j < f.fine_first[i + 1] && !all_hit(); ++j) {
        if (!reaches(fine + j * 3 * L, f.fine[4 * j + 3], in_coarse, in_fine)) continue;
        for (std::size_t t = f.twig_first[j]; t < f.twig_first[j + 1] && !all_hit(); ++t) {
          place<L>(T, &f.twig[4 * t], leaf_at);
          if (!reaches(leaf_at, f.twig[4 * t + 3], in_fine, in_twig)) continue;
          for (std::size_t k = f.twig_leaf[t]; k < f.twig_leaf[t + 1] && !all_hit(); ++k) {
          place<L>(T, &f.leaf[4 * k], leaf_at);
          if (!reaches(leaf_at, f.leaf[4 * k + 3], in_twig, in_leaf)) continue;
          for (std::size_t w = f.witness_first[k]; w < f.witness_first[k + 1]; ++w) {
            place<L>(T, &f.witness[3 * w], leaf_at);
            to_frame<L>(o, leaf_at, leaf_at + L, leaf_at + 2 * L, lx, ly, lz);
            level_distance<L>(o.kind, o.p, level, lx, ly, lz, d);
            for (std::size_t l = 0; l < L; ++l) hit[l] |= in_leaf[l] & (d[l] < 0 ? 1 : 0);
          }
          }
        }
      }
    }
    for (std::size_t l = 0; l < L; ++l) h[l] |= want[l] & hit[l];
    settle();
  };
  // Shape g's inner balls against scene primitive o, for the lanes that `want`: h[l].
  const auto scene_hits = [&](std::size_t g, const FusedObstacle& o) {
    const FusedShape& shape = f.shapes[g];
    const double* inner = lanes.inner(g);
    double lx[L], ly[L], lz[L];
    for (std::size_t l = 0; l < L; ++l) hit[l] = 0;
    for (std::size_t i = shape.inner_first; i < shape.inner_end; ++i) {
      const double* c = inner + i * 3 * L;
      to_frame<L>(o, c, c + L, c + 2 * L, lx, ly, lz);
      level_distance<L>(o.kind, o.p, level, lx, ly, lz, d);
      for (std::size_t l = 0; l < L; ++l) hit[l] |= d[l] < f.inner[4 * i + 3];
      if (all_hit()) break;
    }
    for (std::size_t l = 0; l < L; ++l) {
      if (!(want[l] & hit[l])) continue;
      if (shape.kind == kMeshKind) {
        const double* W = lanes.placement(g);
        double r[9], t[3];
        lane_of<L>(W, l, r, t);
        if (!reaches_out(o.kind, o.p, level[l], o.rt, o.t, r, t, shape.box_lo, shape.box_hi))
          continue;
      }
      h[l] = 1;
    }
    settle();
  };
  // Shape g's bounding ball (placed: b) against scene shape o, then its coarse and fine
  // balls for the lanes it leaves near, then its inner balls for a hit. boxed, bit l: lane
  // l's ball box meets o's box (the lanes it leaves apart are proven free of o: below's
  // bound of a mesh, its outer capsule, may be looser than its box, and a lane's verdict
  // must not depend on the other rows of its block). Returns whether a lane was newly
  // proven colliding (limit and, for a shape with inner balls, level: g's).
  const auto scene_pair = [&](std::size_t g, const double* b, const FusedObstacle& o,
                              std::int64_t boxed) CUKEKIN_LAMBDA_INLINE {
    const FusedShape& shape = f.shapes[g];
    below<L>(o, b, b + L, b + 2 * L, d);
    for (std::size_t l = 0; l < L; ++l) {
      const auto box_near = static_cast<std::uint8_t>((boxed >> l) & 1);
      near_bound[l] = near(d[l] - shape.radius, limit[l]) & box_near;
    }
    if (!any_open<L>(near_bound, x)) return false;
    const bool hunting = shape.inner_end > shape.inner_first && o.kind != kMeshKind;
    std::copy(near_bound, near_bound + L, nearby);
    if constexpr (kLeaf) {
      // The second pass (open lanes only): the leaves where a fine ball is near, then, for
      // a mesh against a primitive, the witnesses of the leaves that reach into it. The
      // first pass hunted every pair an inner ball could hit (balls apart: no hit).
      // With `record` (a row's listed pairs alone) the pairs the leaves leave open are
      // listed again, and only the lanes this pair leaves open are searched for a witness.
      begin_pair();
      if (any_open<L>(nearby, u)) scene_free(g, o, true);
      end_pair(g * f.scene.size() + static_cast<std::size_t>(&o - f.scene.data()));
      if (shape.kind != kMeshKind || o.kind == kMeshKind) return false;
      const std::uint8_t* searched = record ? pair_open : near_bound;
      for (std::size_t l = 0; l < L; ++l) want[l] = searched[l] & u[l] & (1 - far[l]);
      if (!any_open<L>(want, x)) return false;
      scene_witness(g, o);
      return true;
    } else {
      begin_pair();
      if (any_open<L>(nearby, u)) scene_free(g, o, false);
      end_pair(g * f.scene.size() + static_cast<std::size_t>(&o - f.scene.data()));
      const std::uint8_t* searched = record ? pair_open : near_bound;
      if (!(hunting && open_near(searched))) return false;
      below<L>(o, b, b + L, b + 2 * L, centre);  // d's again (scene_free reused d)
      reach_of(shape, searched, reach);
      if (!hunt(reach)) return false;
      scene_hits(g, o);
      return true;
    }
  };
  // The scene shapes shape g's chain lets come near (nearest first: past the largest limit,
  // none can): reach_gap ascending, so the first past it ends them (NaN: none past).
  const auto reachable_of = [&](std::size_t g, double grow) {
    const double* gaps = f.reach_gap.data() + g * f.scene.size();
    return static_cast<std::size_t>(
        std::partition_point(gaps, gaps + f.scene.size(),
                             [grow](double gap) { return !(gap > grow); }) -
        gaps);
  };
  // The distance of two placed balls' centres (3 x L each) less their radii.
  const auto gap = [&](const double* a, const double* c, double ra, double rc, double* out) {
    for (std::size_t l = 0; l < L; ++l) {
      const double x = a[l] - c[l], y = a[L + l] - c[L + l], z = a[2 * L + l] - c[2 * L + l];
      out[l] = std::sqrt(x * x + y * y + z * z) - ra - rc;
    }
  };
  // out[l]: two placed balls (centres 3 x L each) within limit[l] of each other, their
  // distance squared without a root: apart where |a - c|^2 > (limit + ra + rc)^2 (the
  // limit's kSlack covers the squares' rounding; NaN or inf: near).
  const auto near_balls = [&](const double* a, const double* c, double ra, double rc,
                              std::uint8_t* out) {
    for (std::size_t l = 0; l < L; ++l) {
      const double dx = a[l] - c[l], dy = a[L + l] - c[L + l], dz = a[2 * L + l] - c[2 * L + l];
      const double t = limit[l] + ra + rc;
      out[l] = !(dx * dx + dy * dy + dz * dz > t * t);
    }
  };
  // Shape gm's inner balls against arm primitive gs, for the lanes that `want`: h[l].
  const auto pair_hits = [&](std::size_t gm, std::size_t gs) {
    const FusedShape &sm = f.shapes[gm], &ss = f.shapes[gs];
    const double* Ws = lanes.placement(gs);
    const double* inner = lanes.inner(gm);
    double lx[L], ly[L], lz[L];
    for (std::size_t l = 0; l < L; ++l) hit[l] = 0;
    for (std::size_t i = sm.inner_first; i < sm.inner_end; ++i) {
      const double* c = inner + i * 3 * L;
      for (std::size_t l = 0; l < L; ++l) {  // x = r^T (c - t), in gs's frame
        const double u0 = c[l] - Ws[9 * L + l], v0 = c[L + l] - Ws[10 * L + l],
                     w0 = c[2 * L + l] - Ws[11 * L + l];
        lx[l] = Ws[l] * u0 + Ws[3 * L + l] * v0 + Ws[6 * L + l] * w0;
        ly[l] = Ws[L + l] * u0 + Ws[4 * L + l] * v0 + Ws[7 * L + l] * w0;
        lz[l] = Ws[2 * L + l] * u0 + Ws[5 * L + l] * v0 + Ws[8 * L + l] * w0;
      }
      level_distance<L>(ss.kind, ss.size, level, lx, ly, lz, d);
      for (std::size_t l = 0; l < L; ++l) hit[l] |= d[l] < f.inner[4 * i + 3];
      if (all_hit()) break;
    }
    for (std::size_t l = 0; l < L; ++l) {
      if (!(want[l] & hit[l])) continue;
      if (sm.kind == kMeshKind) {
        const double* Wm = lanes.placement(gm);
        double r[9], t[3], rs[9], ts[3], rt[9];
        lane_of<L>(Wm, l, r, t);
        lane_of<L>(Ws, l, rs, ts);
        for (int i = 0; i < 3; ++i)
          for (int k = 0; k < 3; ++k) rt[3 * i + k] = rs[3 * k + i];
        if (!reaches_out(ss.kind, ss.size, level[l], rt, ts, r, t, sm.box_lo, sm.box_hi))
          continue;
      }
      h[l] = 1;
    }
    settle();
  };
  // Shape gm's balls against arm primitive gs's solid, for the lanes near_bound leaves near
  // (nearby: the same): u[l] for the lanes they leave near; with `leaves`, a near fine
  // ball's leaves decide it.
  const auto pair_free = [&](std::size_t gm, std::size_t gs, bool leaves) {
    const FusedShape &sm = f.shapes[gm], &ss = f.shapes[gs];
    // Each coarse ball first against gs's bounding ball (which holds gs: apart from it
    // is apart from gs), so gs's placement is composed, and its solid tested, only for
    // the balls that reach it.
    const double* W = nullptr;
    const double* cm = lanes.coarse(gm);
    const double* bs = s.bound.data() + gs * 3 * L;
    for (std::size_t i = sm.coarse_first; i < sm.coarse_end; ++i) {
      const double* c = cm + i * 3 * L;
      near_balls(c, bs, f.coarse[4 * i + 3], ss.radius, coarse_near);
      for (std::size_t l = 0; l < L; ++l) coarse_near[l] &= near_bound[l];
      if (!any_open<L>(coarse_near, u)) continue;
      if (W == nullptr) W = lanes.placement(gs);
      solid_below<L>(ss.kind, ss.size, W, c, c + L, c + 2 * L, d);
      for (std::size_t l = 0; l < L; ++l)
        nearby[l] = near(d[l] - f.coarse[4 * i + 3], limit[l]) & coarse_near[l];
      if (!any_open<L>(nearby, u)) continue;
      const double* fm = lanes.fine(gm, i);
      for (std::size_t l = 0; l < L; ++l) fine_near[l] = 0;
      for (std::size_t j = f.fine_first[i]; j < f.fine_first[i + 1]; ++j) {
        const double* e = fm + j * 3 * L;
        solid_below<L>(ss.kind, ss.size, W, e, e + L, e + 2 * L, d);
        for (std::size_t l = 0; l < L; ++l)
          leaf_near[l] = near(d[l] - f.fine[4 * j + 3], limit[l]) & nearby[l];
        if (!leaves) {
          for (std::size_t l = 0; l < L; ++l) fine_near[l] |= leaf_near[l];
        } else if (any_open<L>(leaf_near, u)) {  // near: its leaves decide it
          leaves_of(lanes.joint(gm), j, leaf_near,
                    [&](const double* c, double radius, std::uint8_t* out) {
                      solid_below<L>(ss.kind, ss.size, W, c, c + L, c + 2 * L, d);
                      for (std::size_t l = 0; l < L; ++l) out[l] = near(d[l] - radius, limit[l]);
                    });
          for (std::size_t l = 0; l < L; ++l) fine_near[l] |= leaf_near[l] & leaves_near[l];
        }
        if (settled<L>(nearby, fine_near, u)) break;
      }
      for (std::size_t l = 0; l < L; ++l) u[l] |= nearby[l] & fine_near[l];
      if (all_set<L>(u)) break;
    }
  };
  // Mesh gm's witnesses against arm primitive gs (self pair p), for the lanes that
  // `want`: h[l] (scene_witness's search, gs's solid for the scene shape).
  const auto pair_witness = [&](std::size_t p, std::size_t gm, std::size_t gs) {
    const FusedShape &sm = f.shapes[gm], &ss = f.shapes[gs];
    level_of(shapes + p, level);
    const double* W = lanes.placement(gs);
    const double* coarse = lanes.coarse(gm);
    const double* T = lanes.joint(gm);
    double lx[L], ly[L], lz[L];
    std::uint8_t in_coarse[L], in_fine[L], in_twig[L], in_leaf[L];
    for (std::size_t l = 0; l < L; ++l) hit[l] = 0;
    const auto reaches = [&](const double* c, double radius, const std::uint8_t* mask,
                             std::uint8_t* out) {
      solid_below<L>(ss.kind, ss.size, W, c, c + L, c + 2 * L, d);
      int any = 0;
      for (std::size_t l = 0; l < L; ++l) {
        out[l] = mask[l] & (1 - hit[l]) & (d[l] - radius >= level[l] ? 0 : 1);
        any |= out[l];
      }
      return any != 0;
    };
    for (std::size_t i = sm.coarse_first; i < sm.coarse_end && !all_hit(); ++i) {
      if (!reaches(coarse + i * 3 * L, f.coarse[4 * i + 3], want, in_coarse)) continue;
      const double* fine = lanes.fine(gm, i);
      for (std::size_t j = f.fine_first[i]; j < f.fine_first[i + 1] && !all_hit(); ++j) {
        if (!reaches(fine + j * 3 * L, f.fine[4 * j + 3], in_coarse, in_fine)) continue;
        for (std::size_t t = f.twig_first[j]; t < f.twig_first[j + 1] && !all_hit(); ++t) {
          place<L>(T, &f.twig[4 * t], leaf_at);
          if (!reaches(leaf_at, f.twig[4 * t + 3], in_fine, in_twig)) continue;
          for (std::size_t k = f.twig_leaf[t]; k < f.twig_leaf[t + 1] && !all_hit(); ++k) {
          place<L>(T, &f.leaf[4 * k], leaf_at);
          if (!reaches(leaf_at, f.leaf[4 * k + 3], in_twig, in_leaf)) continue;
          for (std::size_t w = f.witness_first[k]; w < f.witness_first[k + 1]; ++w) {
            place<L>(T, &f.witness[3 * w], leaf_at);
            for (std::size_t l = 0; l < L; ++l) {  // x = r^T (c - t), in gs's frame
              const double u0 = leaf_at[l] - W[9 * L + l], v0 = leaf_at[L + l] - W[10 * L + l],
                           w0 = leaf_at[2 * L + l] - W[11 * L + l];
              lx[l] = W[l] * u0 + W[3 * L + l] * v0 + W[6 * L + l] * w0;
              ly[l] = W[L + l] * u0 + W[4 * L + l] * v0 + W[7 * L + l] * w0;
              lz[l] = W[2 * L + l] * u0 + W[5 * L + l] * v0 + W[8 * L + l] * w0;
            }
            level_distance<L>(ss.kind, ss.size, level, lx, ly, lz, d);
            for (std::size_t l = 0; l < L; ++l) hit[l] |= in_leaf[l] & (d[l] < 0 ? 1 : 0);
          }
          }
        }
      }
    }
    for (std::size_t l = 0; l < L; ++l) h[l] |= want[l] & hit[l];
    settle();
  };
  // Self pair p: its bounding balls, then the other shape's balls against a primitive's
  // solid (or two meshes' balls), then inner balls for a hit. Returns whether a lane was
  // newly searched for a hit.
  const auto self_pair = [&](std::size_t p) CUKEKIN_LAMBDA_INLINE {
    const std::size_t ga = f.pair_a[p], gb = f.pair_b[p];
    const FusedShape &sa = f.shapes[ga], &sb = f.shapes[gb];
    limit_of(shapes + p, limit);
    const double grow = grow_of(limit);
    if (f.pair_reach_gap[p] > grow ||
        apart_boxes(&boxes[6 * ga], &boxes[6 * ga + 3], &boxes[6 * gb], &boxes[6 * gb + 3], grow))
      return false;
    near_balls(s.bound.data() + ga * 3 * L, s.bound.data() + gb * 3 * L, sa.radius, sb.radius,
               near_bound);
    if (!any_open<L>(near_bound, x)) return false;
    std::copy(near_bound, near_bound + L, nearby);
    if (sa.kind != kMeshKind || sb.kind != kMeshKind) {
      // A primitive in the pair: the other shape's balls against it exactly (at least as
      // tight as its balls: it lies inside them), and its inner balls for a hit.
      const std::size_t gm = sb.kind != kMeshKind ? ga : gb, gs = gm == ga ? gb : ga;
      const FusedShape &sm = f.shapes[gm], &ss = f.shapes[gs];
      const bool hunting = sm.inner_end > sm.inner_first;
      if constexpr (kLeaf) {  // as scene_pair's second pass
        begin_pair();
        if (any_open<L>(nearby, u)) pair_free(gm, gs, true);
        end_pair(shapes * f.scene.size() + p);
        if (sm.kind != kMeshKind) return false;
        const std::uint8_t* searched = record ? pair_open : near_bound;
        for (std::size_t l = 0; l < L; ++l) want[l] = searched[l] & u[l] & (1 - far[l]);
        if (!any_open<L>(want, x)) return false;
        pair_witness(p, gm, gs);
        return true;
      } else {
        begin_pair();
        if (any_open<L>(nearby, u)) pair_free(gm, gs, false);
        end_pair(shapes * f.scene.size() + p);
        const std::uint8_t* searched = record ? pair_open : near_bound;
        if (hunting && open_near(searched)) {
          // The bounding balls' gap again, plus gm's radius: gs's distance bound from gm's
          // centre (gm's inner balls lie within inner_reach of it).
          gap(s.bound.data() + ga * 3 * L, s.bound.data() + gb * 3 * L, sa.radius, sb.radius,
              centre);
          for (std::size_t l = 0; l < L; ++l) centre[l] += sm.radius;
          level_of(shapes + p, level);
          reach_of(sm, searched, reach);
          if (hunt(reach)) {
            pair_hits(gm, gs);
            return true;
          }
        }
        return false;
      }
    }
    // Two meshes: their balls prove them apart; nothing proves their surfaces meet.
    begin_pair();
    if (!any_open<L>(nearby, u)) {
      end_pair(shapes * f.scene.size() + p);
      return false;
    }
    const double* ca = lanes.coarse(ga);
    const double* cb = lanes.coarse(gb);
    const double* bb = s.bound.data() + gb * 3 * L;
    for (std::size_t i = sa.coarse_first; i < sa.coarse_end && !all_set<L>(u); ++i) {
      // Against gb's bounding ball first (it holds gb's coarse balls).
      near_balls(ca + i * 3 * L, bb, f.coarse[4 * i + 3], sb.radius, coarse_near);
      if (!any_open<L>(coarse_near, u)) continue;
      for (std::size_t k = sb.coarse_first; k < sb.coarse_end; ++k) {
        near_balls(ca + i * 3 * L, cb + k * 3 * L, f.coarse[4 * i + 3], f.coarse[4 * k + 3],
                   nearby);
        if (!any_open<L>(nearby, u)) continue;
        const double* fa = lanes.fine(ga, i);
        const double* fb = lanes.fine(gb, k);
        for (std::size_t l = 0; l < L; ++l) fine_near[l] = 0;
        for (std::size_t j = f.fine_first[i]; j < f.fine_first[i + 1]; ++j) {
          for (std::size_t m = f.fine_first[k]; m < f.fine_first[k + 1]; ++m) {
            std::uint8_t pair_near[L];
            near_balls(fa + j * 3 * L, fb + m * 3 * L, f.fine[4 * j + 3], f.fine[4 * m + 3],
                       pair_near);
            for (std::size_t l = 0; l < L; ++l) pair_near[l] &= nearby[l];
            if (kLeaf && any_open<L>(pair_near, u)) {
              // Near: j's leaves against m's ball, then m's against j's (each fine ball
              // holds its part, so all of one side's leaves apart prove the parts apart).
              leaves_of(lanes.joint(ga), j, pair_near,
                        [&](const double* c, double radius, std::uint8_t* out) {
                          near_balls(c, fb + m * 3 * L, radius, f.fine[4 * m + 3], out);
                        });
              for (std::size_t l = 0; l < L; ++l) pair_near[l] &= leaves_near[l];
            }
            if (kLeaf && any_open<L>(pair_near, u)) {
              leaves_of(lanes.joint(gb), m, pair_near,
                        [&](const double* c, double radius, std::uint8_t* out) {
                          near_balls(c, fa + j * 3 * L, radius, f.fine[4 * j + 3], out);
                        });
              for (std::size_t l = 0; l < L; ++l) pair_near[l] &= leaves_near[l];
            }
            for (std::size_t l = 0; l < L; ++l) fine_near[l] |= pair_near[l];
          }
          if (settled<L>(nearby, fine_near, u)) break;
        }
        for (std::size_t l = 0; l < L; ++l) u[l] |= nearby[l] & fine_near[l];
        if (all_set<L>(u)) break;
      }
    }
    end_pair(shapes * f.scene.size() + p);
    return false;
  };
  // One row (L == 1): the pair that proved the thread's last row colliding is tried first
  // (neighbouring configurations and a planner's samples often share it). A hit is a proof,
  // whichever pair gives it, and a row's verdict is the same in any order of its pairs
  // (each pair's tests read only its own outer balls' verdict), so the order changes only
  // the time.
  std::uint32_t hit_pair = kNoPair;  // the pair (FusedScratch::last_hit's code) of this row's hit
  if constexpr (L == 1 && !kLeaf) {
    const std::uint32_t last = s.last_hit;
    if (last != kNoPair && last < shapes * f.scene.size()) {
      const std::size_t g = last / f.scene.size(), k = last % f.scene.size();
      const FusedShape& shape = f.shapes[g];
      limit_of(g, limit);
      if (shape.inner_end > shape.inner_first) level_of(g, level);
      const double reach = shape.radius + limit[0];
      const double* box = f.scene_box.data() + g * f.scene.size() * 6 + k;
      const double* b = s.bound.data() + g * 3 * L;
      const std::size_t n6 = f.scene.size();
      const bool apart = (b[0] - reach > box[3 * n6]) | (box[0] - reach > b[0]) |
                         (b[1] - reach > box[4 * n6]) | (box[n6] - reach > b[1]) |
                         (b[2] - reach > box[5 * n6]) | (box[2 * n6] - reach > b[2]);
      if (!shape.fixed && !apart && !(f.reach_gap[last] > largest(limit)) &&
          scene_pair(g, s.bound.data() + g * 3 * L, f.scene[f.scene_order[last]], 1) && x[0])
        hit_pair = last;
    } else if (self && last != kNoPair) {
      const std::size_t p = last - shapes * f.scene.size();
      if (self_pair(p) && x[0]) hit_pair = last;
    }
  }
  // The second pass of a row whose first listed its open pairs (record: one lane): those
  // pairs alone (FusedScratch::leaf_codes), in the list's order, until a witness hits.
  bool listed = false;
  if constexpr (kLeaf && L == 1) {
    listed = record;
    const std::size_t scenes = f.scene.size();
    for (std::uint32_t i = 0; listed && i < s.leaf_count && !x[0]; ++i) {
      const std::uint32_t code = s.leaf_codes[i];
      if (code >= shapes * scenes) {
        self_pair(code - shapes * scenes);
        continue;
      }
      const std::size_t g = code / scenes;
      limit_of(g, limit);
      if (f.shapes[g].fixed) {  // coal's distance was near: open still
        begin_pair();
        u[0] = 1;
        end_pair(code);
        continue;
      }
      scene_pair(g, s.bound.data() + g * 3 * L, f.scene[code % scenes], 1);
    }
  }
  for (std::size_t g = shapes; g-- > 0 && !listed && !all_set<L>(x);) {  // the end-effector (last) first
    const FusedShape& shape = f.shapes[g];
    limit_of(g, limit);
    const double* b = s.bound.data() + g * 3 * L;
    if (shape.fixed) {  // coal's distance, once: the balls cannot do better
      level_of(g, level);
      for (std::size_t k = 0; k < f.scene.size(); ++k) {
        const double gap = f.fixed_gap[g * f.scene.size() + k];
        const double distance = f.fixed_distance[g * f.scene.size() + k];
        if (record) {
          begin_pair();
          for (std::size_t l = 0; l < L; ++l) u[l] |= near(gap, limit[l]);
          end_pair(g * f.scene.size() + k);
        }
        for (std::size_t l = 0; l < L; ++l) {
          u[l] |= near(gap, limit[l]);
          h[l] |= (distance < level[l]) & u[l] & (1 - far[l]);
        }
      }
      settle();
      continue;
    }
    if (shape.inner_end > shape.inner_first) level_of(g, level);
    const double grow = grow_of(limit);
    const std::size_t count = f.scene.size(), row = g * count;
    if (s.reach_grow[g] != grow) {  // the margins changed: the count again
      s.reach_grow[g] = grow;
      s.reachable[g] = static_cast<std::uint32_t>(reachable_of(g, grow));
    }
    const std::size_t reachable = s.reachable[g];
    const double* lo_x = f.scene_box.data() + row * 6;
    const double *lo_y = lo_x + count, *lo_z = lo_x + 2 * count, *hi_x = lo_x + 3 * count,
                 *hi_y = lo_x + 4 * count, *hi_z = lo_x + 5 * count;
    // Lane by lane, the bounding ball's box against every one of their boxes (cheaper than
    // below): a plain loop over the scene shapes (NaN: near).
    if (L == 1 && reachable <= 64) {
      // One lane, few scene shapes: the near ones as the bits of one word, visited in order.
      const double reach = shape.radius + limit[0];
      const double bx = b[0], by = b[L], bz = b[2 * L];
      std::uint64_t mask = 0;
      for (std::size_t k = 0; k < reachable; ++k) {
        const bool apart = (bx - reach > hi_x[k]) | (lo_x[k] - reach > bx) |
                           (by - reach > hi_y[k]) | (lo_y[k] - reach > by) |
                           (bz - reach > hi_z[k]) | (lo_z[k] - reach > bz);
        mask |= static_cast<std::uint64_t>(!apart) << k;
      }
      while (mask != 0) {
        const auto k = static_cast<std::size_t>(__builtin_ctzll(mask));
        mask &= mask - 1;
        if (scene_pair(g, b, f.scene[f.scene_order[row + k]], 1) && x[0]) {
          hit_pair = static_cast<std::uint32_t>(row + k);
          break;
        }
      }
      continue;
    }
    // First the box of the block's centres, grown by the largest reach, against each scene
    // shape's box: one test a scene shape, not one a lane. Apart there is apart in every
    // lane (rounding is monotone: a lane's centre lies inside, its reach is no larger), so
    // the lanes' tests below run only on the scene shapes it leaves near (a NaN centre:
    // every one).
    const double* lo = &s.centres[6 * g];
    const double* hi = lo + 3;
    const bool nan = s.centres_nan[g] != 0;
    const double most = shape.radius + grow;
    std::uint8_t* keep = s.near_keep.data();
    std::uint32_t* list = s.near_list.data();
    std::size_t listed = 0;
    for (std::size_t k = 0; k < reachable; ++k) {
      const bool apart = !nan & ((lo[0] - most > hi_x[k]) | (lo_x[k] - most > hi[0]) |
                                 (lo[1] - most > hi_y[k]) | (lo_y[k] - most > hi[1]) |
                                 (lo[2] - most > hi_z[k]) | (lo_z[k] - most > hi[2]));
      keep[k] = !apart;
    }
    for (std::size_t k = 0; k < reachable; ++k) {
      list[listed] = static_cast<std::uint32_t>(k);
      listed += keep[k];
    }
    std::int64_t* bits = s.near_bits.data();
    for (std::size_t i = 0; i < listed; ++i) {
      const std::size_t k = list[i];
      std::int64_t near_lanes = 0;
      for (std::size_t l = 0; l < L; ++l) {
        const double reach = shape.radius + limit[l];
        const double bx = b[l], by = b[L + l], bz = b[2 * L + l];
        const bool apart = (bx - reach > hi_x[k]) | (lo_x[k] - reach > bx) |
                           (by - reach > hi_y[k]) | (lo_y[k] - reach > by) |
                           (bz - reach > hi_z[k]) | (lo_z[k] - reach > bz);
        near_lanes |= static_cast<std::int64_t>(!apart) << l;
      }
      bits[i] = near_lanes;
    }
    std::int64_t live = 0;  // the lanes still to decide
    for (std::size_t l = 0; l < L; ++l) live |= static_cast<std::int64_t>(1 - x[l]) << l;
    for (std::size_t i = 0; i < listed; ++i) {
      const std::size_t k = list[i];
      if ((bits[i] & live) == 0) continue;
      if (scene_pair(g, b, f.scene[f.scene_order[row + k]], bits[i])) {
        if (L == 1 && x[0]) hit_pair = static_cast<std::uint32_t>(row + k);
        if (all_set<L>(x)) break;
        live = 0;
        for (std::size_t l = 0; l < L; ++l) live |= static_cast<std::int64_t>(1 - x[l]) << l;
      }
    }
  }
  if constexpr (L == 1) {
    // One lane: the pairs' first tests (their chains' reach, their balls' boxes and their
    // bounding balls: self_pair's, the same arithmetic) in one branch-free pass, 64 pairs
    // to a word, then the rest of self_pair for the pairs they leave near.
    const std::size_t pairs = self && !listed ? f.pair_a.size() : 0;
    const double* bound = s.bound.data();
    for (std::size_t p0 = 0; p0 < pairs && !x[0]; p0 += 64) {
      const std::size_t end = std::min(pairs, p0 + 64);
      std::uint64_t mask = 0;
      for (std::size_t p = p0; p < end; ++p) {
        const std::size_t ga = f.pair_a[p], gb = f.pair_b[p];
        const double m = extra == nullptr ? margin : margin + extra[shapes + p];
        const double lim = std::max(m, 0.0) + kSlack;
        const double grow = lim == lim ? lim : kHuge;
        const double* a = &boxes[6 * ga];
        const double* c = &boxes[6 * gb];
        const bool apart = (f.pair_reach_gap[p] > grow) | (a[0] - grow > c[3]) |
                           (c[0] - grow > a[3]) | (a[1] - grow > c[4]) | (c[1] - grow > a[4]) |
                           (a[2] - grow > c[5]) | (c[2] - grow > a[5]);
        const double dx = bound[3 * ga] - bound[3 * gb], dy = bound[3 * ga + 1] - bound[3 * gb + 1],
                     dz = bound[3 * ga + 2] - bound[3 * gb + 2];
        const double t = lim + f.shapes[ga].radius + f.shapes[gb].radius;
        const bool near_pair = !(dx * dx + dy * dy + dz * dz > t * t);
        mask |= static_cast<std::uint64_t>(!apart & near_pair) << (p - p0);
      }
      while (mask != 0 && !x[0]) {
        const std::size_t p = p0 + static_cast<std::size_t>(__builtin_ctzll(mask));
        mask &= mask - 1;
        if (self_pair(p) && x[0]) hit_pair = static_cast<std::uint32_t>(shapes * f.scene.size() + p);
      }
    }
  } else {
    // A run of pairs that share shape a, their other shapes on one joint (Fused::run_end):
    // a's bounding ball apart from the ball holding theirs, in every lane still to decide,
    // is each pair's first test failing, so the run is skipped (per-row margins: no skip).
    double run[3 * L];
    std::uint8_t run_near[L];
    for (std::size_t p = 0; self && !listed && !all_set<L>(x) && p < f.pair_a.size();) {
      const std::size_t end = f.run_end[p];
      if (uniform && end > p + 1) {
        limit_of(shapes + p, limit);
        place<L>(s.joints.data() + f.run_joint[p] * 12 * L, &f.run_ball[4 * p], run);
        near_balls(s.bound.data() + f.pair_a[p] * 3 * L, run, f.shapes[f.pair_a[p]].radius,
                   f.run_ball[4 * p + 3], run_near);
        if (!any_open<L>(run_near, x)) {
          p = end;
          continue;
        }
      }
      self_pair(p);
      ++p;
    }
  }
  if constexpr (L == 1) {
    if (hit_pair != kNoPair) s.last_hit = hit_pair;
  }
  for (std::size_t l = 0; l < n; ++l) {
    if constexpr (kLeaf)
      if (decided[l]) continue;
    verdict[l] = h[l] ? kFusedHit : u[l] ? kFusedOpen : kFusedFree;
  }
  if (record) {
    // Beyond kFarPlaced, after an edge's hit (unchecked) or past the cap: the whole row.
    for (std::size_t l = 0; l < n; ++l)
      if (far[l] || (x[l] && !h[l]) || s.open_count[l] > cap) s.open_count[l] = kOpenAll;
  }
}

// The first pass, then, where it leaves a lane open, the second (the leaves and witnesses).
template <std::size_t L>
CUKEKIN_INLINE void both_passes(const Fused& f, FusedScratch& s, const double* q, std::size_t n,
                                double margin, bool self, const double* extra, bool first,
                                bool record, std::uint8_t* verdict) {
  // A block's first pass lists nothing (refining every pair in its open lanes would cost a
  // batch more than it saves: docs/performance.md, "Issue 33, the open rows' own pairs").
  lanes_body<L, false>(f, s, q, n, margin, self, extra, first, L == 1 && record, verdict);
  if (f.leaf.empty()) {
    if (L > 1 && record) std::fill(s.open_count, s.open_count + L, kOpenAll);
    return;
  }
  if constexpr (L == 1) {
    if (verdict[0] != kFusedOpen) return;
    // The open pairs listed: the leaves and witnesses on those alone, which list the
    // pairs still open; else every pair again (the list, if any, stays the first's).
    const bool listed = record && s.open_count[0] != kOpenAll;
    if (listed) {
      s.leaf_count = s.open_count[0];
      std::copy(s.open_codes.begin(), s.open_codes.begin() + s.leaf_count, s.leaf_codes.begin());
    }
    lanes_body<1, true>(f, s, q, n, margin, self, extra, first, listed, verdict);
  } else {
    // A block's open rows each as a block of one with its list (the same verdict as alone):
    // a second pass of the whole block would re-run every scan in every lane, which cost the
    // Panda's batch more than the exact path it spared (docs/performance.md, "Issue 33, the
    // leaf balls"). From the last row down, so that row l's list, moved to lane l, is not
    // overwritten; on an edge, only the rows before its first hit.
    if (record) std::fill(s.open_count, s.open_count + L, kOpenAll);
    std::size_t end = n;
    for (std::size_t l = 0; l < n; ++l)
      if (first && verdict[l] == kFusedHit) {
        end = l;
        break;
      }
    const std::size_t width = f.shapes.size() + f.pair_a.size();
    for (std::size_t l = end; l-- > 0;) {
      if (verdict[l] != kFusedOpen) continue;
      const double* row = q + l * f.nq;
      const double* row_extra = extra == nullptr ? nullptr : extra + l * width;
      both_passes<1>(f, s, row, 1, margin, self, row_extra, false, true, verdict + l);
      if (!record || l == 0) continue;
      const std::uint32_t count = s.open_count[0];
      s.open_count[l] = count;
      if (count != kOpenAll)
        std::copy(s.open_codes.begin(), s.open_codes.begin() + count,
                  s.open_codes.begin() + l * s.open_cap);
    }
    if (record && (end == 0 || verdict[0] != kFusedOpen)) s.open_count[0] = kOpenAll;
  }
}

}  // namespace

// The block of kLanes rows and the single row (one lane: nothing to gain from width).
CUKEKIN_DISPATCH(fused_lanes,
                 (const Fused& f, FusedScratch& s, const double* q, std::size_t n, double margin,
                  bool self, const double* extra, bool first, bool record, std::uint8_t* verdict),
                 (f, s, q, n, margin, self, extra, first, record, verdict)) {
  if (n == 1)
    both_passes<1>(f, s, q, n, margin, self, extra, first, record, verdict);
  else
    both_passes<kLanes>(f, s, q, n, margin, self, extra, first, record, verdict);
}

void fused_scratch(const Fused& f, FusedScratch& s) {
  s.joints.assign(f.joints.size() * 12 * kLanes, 0.0);
  s.shapes.assign(f.shapes.size() * 12 * kLanes, 0.0);
  s.bound.assign(f.shapes.size() * 3 * kLanes, 0.0);
  s.coarse.assign(f.coarse.size() / 4 * 3 * kLanes, 0.0);
  s.fine.assign(f.fine.size() / 4 * 3 * kLanes, 0.0);
  s.inner.assign(f.inner.size() / 4 * 3 * kLanes, 0.0);
  s.boxes.assign(f.shapes.size() * 6, 0.0);
  s.near_bits.assign(f.scene.size(), 0);
  s.near_list.assign(f.scene.size(), 0);
  s.near_keep.assign(f.scene.size(), 0);
  s.centres.assign(f.shapes.size() * 6, 0.0);
  s.centres_nan.assign(f.shapes.size(), 0);
  s.shape_placed.assign(f.shapes.size(), 0);
  s.coarse_placed.assign(f.shapes.size(), 0);
  s.fine_placed.assign(f.coarse.size() / 4, 0);
  s.inner_placed.assign(f.shapes.size(), 0);
  s.block = 0;
  s.last_hit = kNoPair;
  s.reach_grow.assign(f.shapes.size(), std::numeric_limits<double>::quiet_NaN());
  s.reachable.assign(f.shapes.size(), 0);
  const std::size_t codes = f.shapes.size() * f.scene.size() + f.pair_a.size() + 1;
  s.open_cap = static_cast<std::uint32_t>(std::min<std::size_t>(codes, kOpenCap));
  s.open_codes.assign(kLanes * s.open_cap, 0);
  s.leaf_codes.assign(s.open_cap, 0);
  s.leaf_count = 0;
  std::fill(s.open_count, s.open_count + kLanes, kOpenAll);
}

std::size_t fused_block(const Fused& f, FusedScratch& s, const double* q, std::size_t n,
                        double margin, bool self, const double* extra, std::uint8_t* verdict,
                        bool first, bool record) {
  if (n == 0) return 0;
  fused_lanes(f, s, q, std::min(n, kLanes), margin, self, extra, first, record, verdict);
  std::size_t count = 0;  // an edge's rows: those before its first proven colliding
  for (std::size_t l = 0; l < std::min(n, kLanes) && !(first && verdict[l] == kFusedHit); ++l)
    count += verdict[l] == kFusedOpen;
  return count;
}

}  // namespace cukekin::col

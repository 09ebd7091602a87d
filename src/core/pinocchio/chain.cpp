// The chain kernels of chain.hpp: blocks of kBlock configurations, structure of arrays.
//
// Built with -ffp-contract=off -fno-math-errno (CMakeLists.txt): no FMA contraction, so
// every SIMD clone, block position and thread computes a row with the same roundings.
#include "pinocchio/chain.hpp"

#include <algorithm>
#include <vector>

#include "common/blocks.hpp"
#include "common/simd.hpp"
#include "common/sincos.hpp"
#include "common/stream.hpp"

namespace cukekin::pin {
namespace {

constexpr int kBlock = 8;

// The frames of a block (common/blocks.hpp): rotation r (row-major entries) and origin p [m].
using Frames = BlockFrames<kBlock>;

// Where a joint sits, per row, for the Jacobian: its axis w and its origin o in base axes.
struct Axes {
  double w[3][kBlock];
  double o[3][kBlock];
};

CUKEKIN_INLINE void set(Frames& f, const Rigid& t, int m) {
  for (int k = 0; k < 9; ++k)
    for (int r = 0; r < m; ++r) f.r[k][r] = t.r[k];
  for (int k = 0; k < 3; ++k)
    for (int r = 0; r < m; ++r) f.p[k][r] = t.p[k];
}

// f = f * t.
CUKEKIN_INLINE void place(Frames& f, const Rigid& t, int m) {
  if (t.moves) {
    for (int i = 0; i < 3; ++i)
      for (int r = 0; r < m; ++r)
        f.p[i][r] = f.p[i][r] + (f.r[3 * i][r] * t.p[0] + f.r[3 * i + 1][r] * t.p[1] +
                                 f.r[3 * i + 2][r] * t.p[2]);
  }
  if (t.rotates) {
    for (int i = 0; i < 3; ++i) {
      for (int r = 0; r < m; ++r) {
        const double a0 = f.r[3 * i][r], a1 = f.r[3 * i + 1][r], a2 = f.r[3 * i + 2][r];
        for (int j = 0; j < 3; ++j)
          f.r[3 * i + j][r] = a0 * t.r[j] + a1 * t.r[3 + j] + a2 * t.r[6 + j];
      }
    }
  }
}

// f = f * Rot about a base axis: columns a and b turn (RX: 1, 2; RY: 2, 0; RZ: 0, 1).
CUKEKIN_INLINE void turn(Frames& f, int a, int b, const double* c, const double* s, int m) {
  for (int i = 0; i < 3; ++i) {
    double* x = f.r[3 * i + a];
    double* y = f.r[3 * i + b];
    for (int r = 0; r < m; ++r) {
      const double xr = x[r], yr = y[r];
      x[r] = xr * c[r] + yr * s[r];
      y[r] = yr * c[r] - xr * s[r];
    }
  }
}

// f = f * Rot(axis, c, s), Rot as Pinocchio's toRotationMatrix writes it.
CUKEKIN_INLINE void turn_axis(Frames& f, const double* axis, const double* c, const double* s,
                              int m) {
  const double x = axis[0], y = axis[1], z = axis[2];
  double rot[9][kBlock];
  for (int r = 0; r < m; ++r) {
    const double sx = s[r] * x, sy = s[r] * y, sz = s[r] * z;
    const double cm = 1.0 - c[r];
    const double cx = cm * x, cy = cm * y, cz = cm * z;
    const double xy = cx * y, xz = cx * z, yz = cy * z;
    rot[0][r] = cx * x + c[r];
    rot[1][r] = xy - sz;
    rot[2][r] = xz + sy;
    rot[3][r] = xy + sz;
    rot[4][r] = cy * y + c[r];
    rot[5][r] = yz - sx;
    rot[6][r] = xz - sy;
    rot[7][r] = yz + sx;
    rot[8][r] = cz * z + c[r];
  }
  for (int i = 0; i < 3; ++i) {
    for (int r = 0; r < m; ++r) {
      const double a0 = f.r[3 * i][r], a1 = f.r[3 * i + 1][r], a2 = f.r[3 * i + 2][r];
      for (int j = 0; j < 3; ++j)
        f.r[3 * i + j][r] = a0 * rot[j][r] + a1 * rot[3 + j][r] + a2 * rot[6 + j][r];
    }
  }
}

// w = f.r * axis, o = f.p.
CUKEKIN_INLINE void record(const Frames& f, const double* axis, Axes& a, int m) {
  for (int i = 0; i < 3; ++i) {
    for (int r = 0; r < m; ++r) {
      a.w[i][r] = f.r[3 * i][r] * axis[0] + f.r[3 * i + 1][r] * axis[1] +
                  f.r[3 * i + 2][r] * axis[2];
      a.o[i][r] = f.p[i][r];
    }
  }
}

bool prismatic(Motion motion) { return motion >= Motion::kPrismaticX; }

// Scratch memory of a call: on the stack for chains of common sizes, else on the heap.
template <class T, std::size_t kStack>
class Scratch {
 public:
  explicit Scratch(std::size_t n) : data_(n <= kStack ? stack_ : nullptr) {
    if (data_ == nullptr) {
      heap_.resize(n);
      data_ = heap_.data();
    }
  }
  T* data() { return data_; }

 private:
  alignas(64) T stack_[kStack];  // aligned for the streaming stores
  std::vector<T> heap_;
  T* data_;
};

constexpr std::size_t kStackJoints = 16;

// The frame of m rows of q (rows of nq values); with axes != nullptr, each joint's axis and
// origin too (one Axes per joint). angle, c, s: count * m values each.
CUKEKIN_INLINE void walk(const Chain& ch, const double* q, int m, Frames& f, Axes* axes,
                         double* angle, double* c, double* s) {
  const std::size_t nq = ch.nq;
  const std::size_t count = ch.joints.size();
  if (count == 0) {
    set(f, ch.frame, m);
    return;
  }
  // Every joint's angle first, then one sincos over them all: it vectorises across the
  // joints as well as the rows (a single configuration too).
  for (std::size_t k = 0; k < count; ++k) {
    const ChainJoint& j = ch.joints[k];
    const double* qj = q + j.iq;
    double* a = angle + k * static_cast<std::size_t>(m);
    if (j.motion >= Motion::kUnboundedX && j.motion <= Motion::kUnboundedAxis)
      for (int r = 0; r < m; ++r) a[r] = 0.0;
    else
      for (int r = 0; r < m; ++r) a[r] = qj[r * nq];
  }
  sincos_array(angle, c, s, static_cast<int>(count) * m);
  for (std::size_t k = 0; k < count; ++k) {
    const ChainJoint& j = ch.joints[k];
    if (k == 0)
      set(f, j.placement, m);
    else
      place(f, j.placement, m);
    if (axes != nullptr) record(f, j.axis, axes[k], m);
    const std::size_t at = k * static_cast<std::size_t>(m);
    double* ck = c + at;
    double* sk = s + at;
    if (j.motion >= Motion::kUnboundedX && j.motion <= Motion::kUnboundedAxis) {
      const double* qj = q + j.iq;
      for (int r = 0; r < m; ++r) {
        ck[r] = qj[r * nq];
        sk[r] = qj[r * nq + 1];
      }
    }
    switch (j.motion) {
      case Motion::kRevoluteX:
      case Motion::kUnboundedX:
        turn(f, 1, 2, ck, sk, m);
        break;
      case Motion::kRevoluteY:
      case Motion::kUnboundedY:
        turn(f, 2, 0, ck, sk, m);
        break;
      case Motion::kRevoluteZ:
      case Motion::kUnboundedZ:
        turn(f, 0, 1, ck, sk, m);
        break;
      case Motion::kRevoluteAxis:
      case Motion::kUnboundedAxis:
        turn_axis(f, j.axis, ck, sk, m);
        break;
      default: {  // prismatic: p += d R axis
        const double* d = angle + at;
        const double ax = j.axis[0], ay = j.axis[1], az = j.axis[2];
        for (int i = 0; i < 3; ++i)
          for (int r = 0; r < m; ++r)
            f.p[i][r] = f.p[i][r] + d[r] * (f.r[3 * i][r] * ax + f.r[3 * i + 1][r] * ay +
                                            f.r[3 * i + 2][r] * az);
        break;
      }
    }
  }
  place(f, ch.frame, m);
}

// Every q entry of block lo (m rows of nq), the entries of joints off the chain and the
// (cos, sin) pairs too: the first row holding a non-finite number, if none was seen yet.
CUKEKIN_INLINE void note_nonfinite(const Chain& ch, const double* q, std::size_t lo, int m,
                                   std::size_t rows, std::size_t& bad) {
  const double* qb = q + ch.nq * lo;
  prefetch_ahead<kBlock>(qb, ch.nq, rows - lo);  // the block after next's q (blocks.hpp)
  if (!all_finite(qb, ch.nq * static_cast<std::size_t>(m)) && bad == rows)
    bad = lo + first_nonfinite_row(qb, static_cast<std::size_t>(m), ch.nq);
}

}  // namespace

CUKEKIN_DISPATCH_RETURNING(std::size_t, chain_fk, (const Chain& ch, const double* q, std::size_t rows, double* out, bool stream),
                 (ch, q, rows, out, stream)) {
  alignas(64) double buf[kBlock * 16];
  const std::size_t angles = ch.joints.size() * kBlock;
  Scratch<double, 3 * kStackJoints * kBlock> scratch(3 * angles);
  Frames f;
  std::size_t bad = rows;
  over_blocks<kBlock>(rows, 16, buf, out, stream, [&](std::size_t lo, int m) CUKEKIN_LAMBDA_INLINE {
    note_nonfinite(ch, q, lo, m, rows, bad);
    double* angle = scratch.data();
    walk(ch, q + ch.nq * lo, m, f, nullptr, angle, angle + angles, angle + 2 * angles);
    put_transforms(f, m, buf);
  });
  return bad;
}

CUKEKIN_DISPATCH_RETURNING(std::size_t, chain_jacobian, (const Chain& ch, const double* q, std::size_t rows, double* out, bool stream),
                 (ch, q, rows, out, stream)) {
  const std::size_t nv = ch.nv, width = 6 * ch.nv, count = ch.joints.size();
  Scratch<Axes, kStackJoints> axes(count);
  Scratch<double, 3 * kStackJoints * kBlock> scratch(3 * count * kBlock);
  Scratch<double, kBlock * 6 * 2 * kStackJoints> out_block(kBlock * width);
  double* buf = out_block.data();
  // Zero once: the columns of the joints off the chain stay zero in every block.
  std::fill(buf, buf + kBlock * width, 0.0);
  Frames f;
  std::size_t bad = rows;
  over_blocks<kBlock>(rows, width, buf, out, stream, [&](std::size_t lo, int m) CUKEKIN_LAMBDA_INLINE {
    note_nonfinite(ch, q, lo, m, rows, bad);
    double* angle = scratch.data();
    walk(ch, q + ch.nq * lo, m, f, axes.data(), angle, angle + count * kBlock,
         angle + 2 * count * kBlock);
    // Row by row, straight into the row-major 6 x nv block (no scatter of a transpose).
    for (int r = 0; r < m; ++r) {
      double* jr = buf + static_cast<std::size_t>(r) * width;
      const double p0 = f.p[0][r], p1 = f.p[1][r], p2 = f.p[2][r];
      for (std::size_t k = 0; k < count; ++k) {
        const Axes& a = axes.data()[k];
        double* jc = jr + ch.joints[k].iv;
        const double w0 = a.w[0][r], w1 = a.w[1][r], w2 = a.w[2][r];
        if (prismatic(ch.joints[k].motion)) {  // [w; 0]
          jc[0] = w0;
          jc[nv] = w1;
          jc[2 * nv] = w2;
          jc[3 * nv] = 0.0;
          jc[4 * nv] = 0.0;
          jc[5 * nv] = 0.0;
        } else {  // [w x (p - o); w]
          const double d0 = p0 - a.o[0][r], d1 = p1 - a.o[1][r], d2 = p2 - a.o[2][r];
          jc[0] = w1 * d2 - w2 * d1;
          jc[nv] = w2 * d0 - w0 * d2;
          jc[2 * nv] = w0 * d1 - w1 * d0;
          jc[3 * nv] = w0;
          jc[4 * nv] = w1;
          jc[5 * nv] = w2;
        }
      }
    }
  });
  return bad;
}

void chain_point(const Chain& ch, const double* q, double* r, double* p, double* columns) {
  const std::size_t count = ch.joints.size();
  Axes axes[kChainPointJoints];
  double angle[3 * kChainPointJoints];
  Frames f;
  // m = 1 is a constant once walk is inlined: its row loops fold away.
  walk(ch, q, 1, f, axes, angle, angle + count, angle + 2 * count);
  for (int k = 0; k < 9; ++k) r[k] = f.r[k][0];
  for (int k = 0; k < 3; ++k) p[k] = f.p[k][0];
  const double p0 = f.p[0][0], p1 = f.p[1][0], p2 = f.p[2][0];
  for (std::size_t k = 0; k < count; ++k, columns += 6) {
    const Axes& a = axes[k];
    const double w0 = a.w[0][0], w1 = a.w[1][0], w2 = a.w[2][0];
    if (prismatic(ch.joints[k].motion)) {
      columns[0] = w0;
      columns[1] = w1;
      columns[2] = w2;
      columns[3] = columns[4] = columns[5] = 0.0;
    } else {  // as chain_jacobian: [w x (p - o); w]
      const double d0 = p0 - a.o[0][0], d1 = p1 - a.o[1][0], d2 = p2 - a.o[2][0];
      columns[0] = w1 * d2 - w2 * d1;
      columns[1] = w2 * d0 - w0 * d2;
      columns[2] = w0 * d1 - w1 * d0;
      columns[3] = w0;
      columns[4] = w1;
      columns[5] = w2;
    }
  }
}

}  // namespace cukekin::pin

// The kinematic chain that carries one frame of a Pinocchio model, as plain numbers, and
// its batched FK and frame Jacobian.
//
// A Pinocchio model places joint j at oMi[j] = oMi[parent] * jointPlacements[j] * M_j(q)
// and a frame at oMi[parentJoint] * placement. The chain keeps, base to tip, the joints of
// model.supports[frame.parentJoint] with their fixed placements (fixed URDF joints are
// already folded into them by Pinocchio) and one motion each, and the frame's placement:
//   revolute about X, Y, Z or a unit axis a: R = Rot(a, q) (c, s = cos q, sin q);
//   revolute unbounded (URDF continuous, nq = 2): the same with (c, s) = (q0, q1) used as
//     given, not normalised, as Pinocchio does;
//   prismatic along X, Y, Z or a unit axis a: p = a q.
// Rot(a, c, s) is Pinocchio's toRotationMatrix: c I + s [a]x + (1 - c) a a^T.
//
// Free of Pinocchio (the builder, chain_of in model_impl.hpp, reads the model). The
// kernels evaluate blocks of configurations, structure of arrays, as plain loops that
// vectorise: q row-major (rows, nq); transforms (rows, 4, 4) row-major frame-to-base;
// Jacobians (rows, 6, nv), rows [v; w] of the frame's origin in base axes
// (LOCAL_WORLD_ALIGNED), zero columns for the joints that do not carry the frame.
//
// Accuracy: the angles' sines and cosines are the project's vector sincos (within 2 ulp,
// common/sincos.hpp); the products are those of Pinocchio in another order. Against
// Pinocchio: FK within 1e-15 m per metre of reach, Jacobians likewise (tests hold them to
// 1e-12 and 1e-10). Every row is computed by the same operations whatever its place in
// the batch, the batch size, the thread and the SIMD width (no FMA contraction): a single
// configuration and a batch give the same bits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cukekin::pin {

enum class Motion : std::uint8_t {
  kRevoluteX,
  kRevoluteY,
  kRevoluteZ,
  kRevoluteAxis,
  kUnboundedX,
  kUnboundedY,
  kUnboundedZ,
  kUnboundedAxis,
  kPrismaticX,
  kPrismaticY,
  kPrismaticZ,
  kPrismaticAxis,
};

// A rigid transform: rotation r (row-major 3x3) and translation p [m].
struct Rigid {
  double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double p[3] = {0, 0, 0};
  bool rotates = false;  // r is not exactly the identity
  bool moves = false;    // p is not exactly zero
};

struct ChainJoint {
  Motion motion = Motion::kRevoluteZ;
  std::size_t iq = 0, iv = 0;  // its first q entry and its velocity column
  double axis[3] = {0, 0, 1};  // unit axis in the joint's frame
  Rigid placement;             // of the joint's frame in its parent's (after its motion)
};

struct Chain {
  std::vector<ChainJoint> joints;  // base to tip
  Rigid frame;                     // of the frame in the last joint's (in the base if none)
  std::size_t nq = 0, nv = 0;      // the model's
};

// out: rows x 16. `stream`: non-temporal stores (common/stream.hpp). Both return the first
// row of q holding a NaN or an infinity in any of its nq entries, or rows when all are finite.
std::size_t chain_fk(const Chain& chain, const double* q, std::size_t rows, double* out,
                     bool stream);
// out: rows x 6 x nv.
std::size_t chain_jacobian(const Chain& chain, const double* q, std::size_t rows, double* out,
                           bool stream);

// The most joints chain_point takes (its scratch memory is on the stack).
constexpr std::size_t kChainPointJoints = 16;

// One configuration q (nq values) of a chain of at most kChainPointJoints joints: the
// frame's rotation r (row-major 3x3) and origin p [m], and the Jacobian's column of each
// joint of the chain, base to tip, 6 numbers [v; w] each (columns: joints x 6), for the
// numerical IK. The same operations in the same order as chain_fk and chain_jacobian (the
// same bits), on this thread, without their block loop.
void chain_point(const Chain& chain, const double* q, double* r, double* p, double* columns);

}  // namespace cukekin::pin

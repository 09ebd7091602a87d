#include "motion/cycloid.hpp"

#include "common/parallel.hpp"
#include "common/simd.hpp"
#include "common/sincos.hpp"
#include "common/stream.hpp"

namespace cukekin {
namespace {

constexpr int kBlock = 256;  // samples per unit of work
constexpr double kPi = 3.14159265358979311600e+00;
constexpr double kTwoPi = 6.28318530717958623200e+00;

// One move, samples [lo, lo + m): the profile once, then every joint's three rows.
template <class Out>
CUKEKIN_INLINE void unit(const CycloidMoves& mv, std::size_t b, std::size_t lo, int m, Out* q,
                         Out* dq, Out* ddq, bool stream) {
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52
  double tau[kBlock], u[kBlock], c[kBlock], s[kBlock], prof[kBlock], dprof[kBlock],
      ddprof[kBlock];
  const double t0 = mv.t0[b], duration = mv.duration[b];
  for (int i = 0; i < m; ++i) {
    double x = (mv.t[lo + i] - t0) / duration;  // T / T is 1; T * (1 / T) need not be
    x = x > 0.0 ? x : 0.0;
    x = x < 1.0 ? x : 1.0;
    tau[i] = x;
    u[i] = kPi * (x - ((x + kRound) - kRound));  // pi (tau - rint(tau)): exactly 0 at the ends
  }
  sincos_array(u, c, s, m);
  for (int i = 0; i < m; ++i) {
    const double sin2 = 2.0 * (s[i] * c[i]);  // sin(2 pi tau)
    double sv = tau[i] - sin2 * (1.0 / kTwoPi);  // Eq. (14)
    sv = sv > 0.0 ? sv : 0.0;
    prof[i] = sv < 1.0 ? sv : 1.0;
    dprof[i] = 2.0 * (s[i] * s[i]);  // 1 - cos(2 pi tau)
    ddprof[i] = kTwoPi * sin2;
  }
  const std::size_t nj = mv.joints, ns = mv.samples;
  for (std::size_t j = 0; j < nj; ++j) {
    const std::size_t k = b * nj + j;
    const double q0 = mv.q0[k], step = mv.step[k], qf = mv.qf[k];
    const double rate = mv.rate[k], accel = mv.accel[k];
    alignas(64) Out qr[kBlock], dqr[kBlock], ddqr[kBlock];
    for (int i = 0; i < m; ++i) {
      const double value = q0 + step * prof[i];  // Eq. (17)
      qr[i] = static_cast<Out>(tau[i] >= 1.0 ? qf : value);
      dqr[i] = static_cast<Out>(rate * dprof[i]);     // Eq. (18)
      ddqr[i] = static_cast<Out>(accel * ddprof[i]);  // Eq. (19)
    }
    const std::size_t count = static_cast<std::size_t>(m);
    put(q + k * ns + lo, qr, count, stream);
    put(dq + k * ns + lo, dqr, count, stream);
    put(ddq + k * ns + lo, ddqr, count, stream);
  }
}

template <class Out>
CUKEKIN_INLINE void units(const CycloidMoves& mv, std::size_t first, std::size_t last, Out* q,
                          Out* dq, Out* ddq) {
  const std::size_t per_move = (mv.samples + kBlock - 1) / kBlock;
  // Large outputs are streamed; a row whose start is not 16-byte aligned (N odd) falls
  // back to ordinary stores inside put().
  const bool stream = 3 * mv.moves * mv.joints * mv.samples * sizeof(Out) >= kStreamBytes;
  for (std::size_t w = first; w < last; ++w) {
    const std::size_t b = w / per_move, lo = (w % per_move) * kBlock;
    const std::size_t left = mv.samples - lo;
    unit(mv, b, lo, static_cast<int>(left < kBlock ? left : kBlock), q, dq, ddq, stream);
  }
  stream_fence(stream);
}

CUKEKIN_DISPATCH(units_f64, (const CycloidMoves& mv, std::size_t first, std::size_t last, double* q, double* dq, double* ddq),
                 (mv, first, last, q, dq, ddq)) {
  units(mv, first, last, q, dq, ddq);
}

CUKEKIN_DISPATCH(units_f32, (const CycloidMoves& mv, std::size_t first, std::size_t last, float* q, float* dq, float* ddq),
                 (mv, first, last, q, dq, ddq)) {
  units(mv, first, last, q, dq, ddq);
}

std::size_t unit_count(const CycloidMoves& mv) {
  return mv.moves * ((mv.samples + kBlock - 1) / kBlock);
}

// Units per thread at least: ~64k joint-samples, so a thread's start is paid back.
std::size_t grain(const CycloidMoves& mv) {
  const std::size_t per_unit = kBlock * (mv.joints > 0 ? mv.joints : 1);
  return 65536 / per_unit + 1;
}

}  // namespace

namespace {

// The work split over the threads, each range of units computed by `kernel`.
template <class Out, class Kernel>
void sample_units(const CycloidMoves& mv, Out* q, Out* dq, Out* ddq, Kernel kernel, Cancel* cancel) {
  if (mv.joints == 0 || mv.samples == 0) return;
  const std::size_t count = unit_count(mv), per_thread = grain(mv);
  if (count < 2 * per_thread) {  // one thread's work: skip the thread count (it reads /sys)
    kernel(mv, 0, count, q, dq, ddq);
    return;
  }
  parallel_for(
      count, per_thread, [&](std::size_t lo, std::size_t hi) { kernel(mv, lo, hi, q, dq, ddq); }, cancel);
}

}  // namespace

void cycloid_sample(const CycloidMoves& mv, double* q, double* dq, double* ddq, Cancel* cancel) {
  sample_units(mv, q, dq, ddq, units_f64, cancel);
}

void cycloid_sample(const CycloidMoves& mv, float* q, float* dq, float* ddq, Cancel* cancel) {
  sample_units(mv, q, dq, ddq, units_f32, cancel);
}

}  // namespace cukekin

// Pinocchio side of arm.hpp: batched FK / Jacobian and the batched LM IK.
#include "pinocchio/arm.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <type_traits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "common/blocks.hpp"
#include "common/parallel.hpp"
#include "common/stream.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/algorithm/joint-configuration.hpp"
#include "pinocchio/algorithm/kinematics.hpp"
#include "pinocchio/chain.hpp"
#include "pinocchio/model_impl.hpp"
#include "pinocchio/seed_bank.hpp"
#include "pinocchio/multibody/data.hpp"
#include "pinocchio/spatial/explog.hpp"

namespace cukekin::pin {

namespace pn = ::pinocchio;
using Eigen::Index;
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using Matrix6x = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

int Robot::nq() const { return impl_->model.nq; }
int Robot::nv() const { return impl_->model.nv; }

std::size_t Robot::frame_count() const { return impl_->model.frames.size(); }

bool Robot::has_chain(std::size_t frame) const { return impl_->chain(frame) != nullptr; }

std::vector<std::string> Robot::frame_names() const {
  std::vector<std::string> names;
  for (const auto& frame : impl_->model.frames) names.push_back(frame.name);
  return names;
}

std::vector<std::string> Robot::joint_names() const {
  std::vector<std::string> names;
  const auto& m = impl_->model;
  for (std::size_t j = 1; j < m.joints.size(); ++j)
    if (m.joints[j].nq() > 0) names.push_back(m.names[j]);
  return names;
}

static std::vector<double> to_vector(const VectorXd& v) { return {v.data(), v.data() + v.size()}; }

std::vector<double> Robot::lower() const { return to_vector(impl_->lower); }
std::vector<double> Robot::upper() const { return to_vector(impl_->upper); }
std::vector<double> Robot::velocity_limit() const { return to_vector(impl_->model.velocityLimit); }
std::vector<double> Robot::neutral() const { return to_vector(impl_->neutral); }
std::vector<std::uint8_t> Robot::bounded() const { return impl_->bounded; }

namespace {

// This thread's pinocchio::Data for a model. Building one costs ~20 us (a hundred
// allocations), more than a single FK: the calling thread keeps its last one between calls;
// the threads of a parallel_for, which end with the call, build theirs once per call.
// Keyed by the model's serial number, never by its address, which a new model may reuse.
pn::Data& thread_data(const ModelImpl& impl) {
  thread_local std::uint64_t owner = 0;
  thread_local std::unique_ptr<pn::Data> data;
  if (!data || owner != impl.serial) {
    data = std::make_unique<pn::Data>(impl.model);
    owner = impl.serial;
  }
  return *data;
}

constexpr std::size_t kGrainKinematics = 256;  // Pinocchio's path: ~0.5 us a row
constexpr std::size_t kGrainChain = 4096;       // the chain kernels: ~0.05 us a row
// A second thread costs a call a roughly fixed 50-450 us of CPU on the 2-core VM under load
// (its start and join, 36 us, and a cold, shared core: benchmarks/ik_threads.py,
// docs/performance.md), the work of 5 to 50 targets: a batch starts one only when each
// thread gets at least kGrainIK targets.
constexpr std::size_t kGrainIK = 16;
// A start whose accepted steps lower the squared error by less than 10 % twice in a row
// (while it is above kStallFloor) is creeping into a local minimum or towards a target
// out of reach: the next start is cheaper. Tuned on the UR5 and Panda benchmarks: it
// cuts their iterations by 20-35 % and an unreachable target's cost by 6-8x.
constexpr double kStallRatio = 0.9;
constexpr int kStallSteps = 2;
constexpr double kStallFloor = 1e-10;
// A start that failed resting on a joint's limit: the bank picks left whose joint lies
// within this share of its range of that value are tried after the others (Starts::avoid).
// On the Panda (real limits; two thirds of its failed first starts end on one) 7 % fewer
// iterations on the AnyUrdfIK goals and 4-5 % on ik_starts.py's own targets, for 0.25
// against 0.1 and 0.5 (docs/performance.md, branch `ur5rate`); the UR5's are unchanged.
constexpr double kAvoidShare = 0.25;

// The Levenberg-Marquardt damping of both loops (solve_one and ChainSolver::run):
// lambda = floor + mu |r|^2, proportional to the squared error as Sugihara's
// (lambda = E + w_n; the floor is w_n), with mu adapted by Nielsen's rule (H. B. Nielsen,
// "Damping parameter in Marquardt's method", IMM-REP-1999-05): after an accepted step mu is
// scaled by max(1/3, 1 - (2 rho - 1)^3), rho the gain ratio (the error's actual decrease
// over the decrease the linear model predicted), and after a rejected one by nu, which
// doubles with each rejection in a row. Before, mu was divided by 10 on every accepted
// step and multiplied by 10 on every rejected one, from mu = 1: a good step (rho near 1)
// still lost a factor of 10, a poor one (rho near 0) gained as much. The rule and the start
// (mu = 0.01: a step from a bank start is mostly Gauss-Newton's) were chosen on the UR5 and
// Panda with their own targets (benchmarks/ik_starts.py) and checked on the benchmark's:
// 12-20 % fewer iterations on FK images and on targets with joints on their limits.
struct Damping {
  static constexpr double kStart = 1e-2;
  static constexpr double kFloor = 1e-8;    // mu's least value
  static constexpr double kCeiling = 1e8;   // past it, the start has stalled: the next one
  double mu = kStart;
  double nu = 2.0;

  double lambda(double floor, double cost) const { return floor + mu * cost; }

  // The gain ratio of a step that solved (J^T J + lambda I) step = -gradient on the joints
  // it moved (the held joints' step and gradient entries are zero): the linear model's
  // decrease of |r|^2 is step . (lambda step - gradient), positive for a nonzero step.
  template <class Vector>
  static double gain(double cost, double trial, const Vector& step, const Vector& gradient,
                     double lambda) {
    const double predicted = step.dot(lambda * step - gradient);
    return predicted > 0.0 ? (cost - trial) / predicted : 1.0;  // rounding: a full step
  }
  void accepted(double rho) {
    const double t = 2.0 * rho - 1.0;
    mu = std::max(mu * std::max(1.0 / 3.0, 1.0 - t * t * t), kFloor);
    nu = 2.0;
  }
  // Whether the start goes on (false: mu passed kCeiling, a local minimum or a limit corner).
  bool rejected() {
    mu *= nu;
    nu *= 2.0;
    return mu <= kCeiling;
  }
};

void write_pose(const pn::SE3& m, double* out) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[4 * r + c] = m.rotation()(r, c);
    out[4 * r + 3] = m.translation()[r];
  }
  out[12] = out[13] = out[14] = 0.0;
  out[15] = 1.0;
}

// splitmix64: a small, fast, well-mixed generator; one stream per (seed, target).
struct SplitMix {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
};

// The random starts' seed of one target: (seed, the bits of its width values) through
// splitmix64, so a target's answer does not depend on its row.
std::uint64_t target_seed(std::uint64_t seed, const double* target, std::size_t width) {
  SplitMix mix{seed};
  std::uint64_t h = mix.next();
  for (std::size_t k = 0; k < width; ++k) {
    std::uint64_t bits;
    std::memcpy(&bits, target + k, sizeof bits);
    mix.state = h ^ bits;
    h = mix.next();
  }
  return h;
}

// Where the starts of one target begin: the caller's seed first (when given; without a
// bank, the neutral configuration), then the bank's picks nearest the target, nearest
// first, then random configurations (uniform inside the limits, a function of the row's
// seed). Each is clamped into the limits by the caller.
struct Starts {
  const ModelImpl& impl;
  const VectorXd* seed;         // nullptr: the first start is the bank's nearest
  const SeedBank* bank;         // nullptr: no bank
  std::int32_t* picks;          // entries of the bank, nearest first (kMostPicks of room)
  int picked;                   // found so far
  int wanted;                   // the bank starts this target may take
  const double* position;       // the target, for the bank's second search
  const double* rotation;       // row-major 3x3, nullptr for a position target
  const BankMetric* metric;
  SplitMix rng;

  // Most targets converge from the first bank start (about 3 in 4 on the UR5 and the
  // Panda): the search first asks for kFirstPicks entries, and for the rest of `wanted`
  // only once those are spent (the entries already tried are not tried again).
  static constexpr int kFirstPicks = 4;

  void at(int attempt, VectorXd& q, VectorXd& tangent) {
    const int k = seed != nullptr ? attempt - 1 : attempt;
    if (k >= picked && k < wanted && bank != nullptr && picked < wanted) more();
    if (k < 0) {
      q = *seed;
    } else if (k < picked) {
      const auto nq = static_cast<Index>(bank->nq);
      q = Eigen::Map<const VectorXd>(bank->q.data() + static_cast<std::size_t>(picks[k]) * bank->nq, nq);
    } else {
      random_configuration(impl, rng, q, tangent);
    }
  }

  // After start `attempt` ended resting on a limit of q entry i (at `value`): the bank picks
  // not yet tried whose entry i lies within `span` of that value go after the others
  // (stable), as they tend to end on the same limit.
  void avoid(int attempt, Index i, double value, double span) {
    const int k = seed != nullptr ? attempt : attempt + 1;  // the next start's pick
    if (bank == nullptr || k < 0) return;
    if (picked < wanted) more();
    if (k >= picked) return;
    const std::size_t nq = bank->nq;
    std::stable_partition(picks + k, picks + picked, [&](std::int32_t e) {
      return std::abs(bank->q[static_cast<std::size_t>(e) * nq + static_cast<std::size_t>(i)] - value) > span;
    });
  }

  // The second search: `wanted` entries, of which those not tried yet follow the first.
  void more() {
    std::int32_t found[SeedBank::kMostPicks];
    const int count = bank->nearest(position, rotation, *metric, wanted, found);
    const int tried = picked;
    for (int j = 0; j < count && picked < wanted; ++j)
      if (std::find(picks, picks + tried, found[j]) == picks + tried) picks[picked++] = found[j];
    wanted = picked;  // no third search
  }

  // A random configuration: the unbounded coordinates from the neutral one by a tangent
  // uniform in [-pi, pi], the bounded ones uniform inside their limits, or (`span` > 0)
  // inside their limits' part within `span` of the neutral configuration. A side of the
  // limits farther than kBankSpan from the neutral value is cut there, and a coordinate
  // whose limits lie that far on both sides (a free-flyer's translation or a prismatic
  // joint of Pinocchio's default limits, +-1.8e308; a revolute joint given +-1e10) is
  // unlimited in practice: it takes the tangent's value, as an unbounded one. Sampled
  // inside its limits, such a start put a floating base 1e308 m (or, in the bank, ~100 m)
  // from a target 1 m away: no start converged, and reachable targets were OUT_OF_REACH.
  static void random_configuration(const ModelImpl& impl, SplitMix& rng, VectorXd& q, VectorXd& tangent,
                                   double span = 0.0) {
    const pn::Model& model = impl.model;
    for (Index i = 0; i < model.nv; ++i) tangent[i] = (2.0 * rng.uniform() - 1.0) * M_PI;
    pn::integrate(model, impl.neutral, tangent, q);
    const double reach = span > 0.0 ? std::min(span, kBankSpan) : kBankSpan;
    for (Index i = 0; i < model.nq; ++i)
      if (impl.bounded[static_cast<std::size_t>(i)]) {
        double lo = impl.lower[i], hi = impl.upper[i];
        const double middle = std::min(hi, std::max(lo, impl.neutral[i]));
        if (middle - lo > kBankSpan && hi - middle > kBankSpan) {
          q[i] = std::min(hi, std::max(lo, q[i]));
          continue;
        }
        lo = std::max(lo, middle - reach);
        hi = std::min(hi, middle + reach);
        q[i] = lo + rng.uniform() * (hi - lo);
      }
  }

  // The bank's sampling span [rad or m] about the neutral configuration: wider than any
  // real joint's range (every real arm's bank samples its whole limits), narrow enough that
  // a joint given limits of +-1e10 (or +-1e308: "unlimited") is sampled where a start can
  // converge (a coordinate of 1e10 holds no more than 1e-6 of precision, far from the
  // tolerance) and where its poses are near the targets, instead of every bank start.
  static constexpr double kBankSpan = 1e3;
};

// The IK problem of one target: error r(q) (6) and its Jacobian dr/dq (6 x nv).
struct Task {
  const ModelImpl& impl;
  pn::Data* data;  // this thread's (thread_data); none on the chain path, which needs none
  pn::FrameIndex frame;
  bool pose;
  Vector3d p_goal;
  Matrix3d r_goal;
  Vector6 sqrt_w;  // row weights (sqrt of the diagonal of W)
  Matrix6x jac_frame;
  const double* eq_a;  // k x nv, row-major: extra rows A q = b (models with nq == nv)
  const double* eq_b;
  int eq_rows;
  const std::uint8_t* moves;  // nq: the entries that move the frame (moving_entries)

  // Weighted error (6 + k) and Jacobian (6 + k) x nv at q; returns the squared error norm.
  double evaluate(const VectorXd& q, VectorXd& err, MatrixXd& jac) {
    jac_frame.setZero();
    pn::computeFrameJacobian(impl.model, *data, q, frame, pn::LOCAL_WORLD_ALIGNED, jac_frame);
    const pn::SE3& placement = data->oMf[frame];
    err.head<3>() = placement.translation() - p_goal;
    jac.topRows<3>() = jac_frame.topRows<3>();
    if (pose) {
      // r_rot = log3(R_goal^T R): with R(q + dq) = R exp(R^T w dq) its Jacobian is
      // Jlog3(R_goal^T R) R^T J_w (Jlog3 is log3's right Jacobian).
      const Matrix3d rel = r_goal.transpose() * placement.rotation();
      double theta;
      const Vector3d log = pn::log3(rel, theta);
      Matrix3d jlog;
      pn::Jlog3(theta, log, jlog);
      err.segment<3>(3) = log;  // rows 3-5 (the equality rows, if any, follow)
      jac.middleRows<3>(3).noalias() = (jlog * placement.rotation().transpose()) * jac_frame.bottomRows<3>();
    } else {
      err.segment<3>(3).setZero();
      jac.middleRows<3>(3).setZero();
    }
    err.head<6>().array() *= sqrt_w.array();
    jac.topRows<6>() = sqrt_w.asDiagonal() * jac.topRows<6>();
    if (eq_rows > 0) {
      const Index nv = jac.cols();
      const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> a(
          eq_a, eq_rows, nv);
      jac.bottomRows(eq_rows) = a;
      err.tail(eq_rows).noalias() = a * q.head(nv);
      for (int k = 0; k < eq_rows; ++k) err[6 + k] -= eq_b[k];
    }
    return err.squaredNorm();
  }
};

bool finite_row(const double* values, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i)
    if (!std::isfinite(values[i])) return false;
  return true;
}

// The q entries that can lower a target's error (1) and those that cannot (0): the
// joints that carry the frame (model.supports of its parent joint; a mimic joint's are its
// primary's) and those that a row of the equality rows reads (a non-zero column of A, k x
// nv row-major: those models have nq == nv). A joint of another branch (a Panda's finger
// for its hand) resting on its limit blocks no step of the frame, and must not make a
// target JOINT_LIMIT.
std::vector<std::uint8_t> moving_entries(const pn::Model& model, pn::FrameIndex frame,
                                         const double* eq_a, int eq_rows) {
  std::vector<std::uint8_t> moves(static_cast<std::size_t>(model.nq), 0);
  using Mimic = pn::JointCollectionDefault::JointModelMimic;
  for (const auto j : model.supports[model.frames[frame].parentJoint]) {
    if (j == 0) continue;  // the universe
    const auto& joint = model.joints[j];
    const auto* mimic = boost::get<Mimic>(&joint.toVariant());
    const int count = mimic != nullptr ? mimic->jmodel().nq() : joint.nq();
    for (int k = 0; k < count; ++k) moves[static_cast<std::size_t>(joint.idx_q() + k)] = 1;
  }
  const auto nv = static_cast<std::size_t>(model.nv);
  for (std::size_t r = 0; r < static_cast<std::size_t>(std::max(eq_rows, 0)); ++r)
    for (std::size_t v = 0; v < nv && v < moves.size(); ++v)
      if (eq_a[r * nv + v] != 0.0) moves[v] = 1;
  return moves;
}

// Whether q entry i rests on a limit that can hold the frame: a bounded entry that moves
// the frame (`moves`, moving_entries), on its limit, and not periodic (periodic_entries:
// such a joint's limits hold none of its poses, which it reaches a turn away; resting on
// one, as a wrist given a start on its +2 pi limit, it blocks nothing).
inline bool on_a_limit(const ModelImpl& impl, const std::uint8_t* moves, const std::uint8_t* periodic,
                       const VectorXd& q, Index i) {
  const auto k = static_cast<std::size_t>(i);
  return moves[k] && impl.bounded[k] && !periodic[k] && (q[i] <= impl.lower[i] || q[i] >= impl.upper[i]);
}

// The status of a solve whose best squared error is `best`: OK under the tolerance, else
// JOINT_LIMIT when the best start ended against a limit that can hold the frame
// (on_a_limit), else OUT_OF_REACH.
Status final_status(const ModelImpl& impl, const std::uint8_t* moves, const std::uint8_t* periodic,
                    const VectorXd& q_best, double best, double tol2) {
  if (best <= tol2) return OK;
  for (Index i = 0; i < impl.model.nq; ++i)
    if (on_a_limit(impl, moves, periodic, q_best, i)) return JOINT_LIMIT;
  return OUT_OF_REACH;
}

// A revolute joint's motion is 2 pi periodic in its angle: the q entries that one revolute
// joint alone reads (no mimic joint copies it, no equality row reads it) and whose limits
// span a turn or more (the UR5's +-2 pi) reach every pose of theirs a turn away too. A
// step of such a joint past one limit is moved a turn back inside them (wrapped_step)
// instead of being clamped there: the same pose, so the start does not rest on a limit
// that no solution needs. On the UR5 two thirds of the first starts that failed ended
// against a +-2 pi limit (docs/performance.md, branch `ur5rate`).
constexpr double kTurn = 2.0 * M_PI;

std::vector<std::uint8_t> periodic_entries(const ModelImpl& impl, const double* eq_a, int eq_rows) {
  const pn::Model& model = impl.model;
  std::vector<std::uint8_t> periodic(static_cast<std::size_t>(model.nq), 0);
  std::vector<int> readers(periodic.size(), 0);
  // A q = b is not periodic in the entries it reads (a non-zero column; such models have nq == nv).
  const auto nv = static_cast<std::size_t>(model.nv);
  for (std::size_t r = 0; r < static_cast<std::size_t>(std::max(eq_rows, 0)); ++r)
    for (std::size_t v = 0; v < nv && v < readers.size(); ++v)
      if (eq_a[r * nv + v] != 0.0) readers[v] += 2;
  using Mimic = pn::JointCollectionDefault::JointModelMimic;
  for (std::size_t j = 1; j < model.joints.size(); ++j) {
    const auto& joint = model.joints[j];
    const auto* mimic = boost::get<Mimic>(&joint.toVariant());
    const int count = mimic != nullptr ? mimic->jmodel().nq() : joint.nq();
    for (int k = 0; k < count; ++k) {
      const auto i = static_cast<std::size_t>(joint.idx_q() + k);
      if (i < readers.size()) readers[i] += 1;
    }
  }
  using JC = pn::JointCollectionDefault;
  for (std::size_t j = 1; j < model.joints.size(); ++j) {
    const auto& joint = model.joints[j];
    const auto& variant = joint.toVariant();  // the joint's type, as chain_of.cpp's motion_of tells it
    const bool revolute = boost::get<JC::JointModelRX>(&variant) != nullptr ||
                          boost::get<JC::JointModelRY>(&variant) != nullptr ||
                          boost::get<JC::JointModelRZ>(&variant) != nullptr ||
                          boost::get<JC::JointModelRevoluteUnaligned>(&variant) != nullptr;
    if (!revolute || joint.nq() != 1) continue;
    const auto i = static_cast<std::size_t>(joint.idx_q());
    const auto q = static_cast<Index>(i);
    if (i < periodic.size() && readers[i] == 1 && impl.bounded[i] && impl.upper[q] - impl.lower[q] >= kTurn)
      periodic[i] = 1;
  }
  return periodic;
}

// A periodic entry's solution value q moved by whole turns to the one nearest the caller's
// seed value s that stays in [lo, hi] (q itself where no turn is nearer): the same pose, to
// the rounding of the angle (~1e-16 rad a turn). The turn back (wrapped_step) can end a
// solve a turn away from where it started; a caller that gives q_near (the arm's present
// configuration) wants the motion to the solution, not a turn more. The turn count is
// clamped to the turns that stay inside the limits (a q_near of 1e300, which may lie
// outside them, asks for 1.6e299) and the candidates are counted in integers: a float
// k += 1 beyond 2**53 turns left k where it was and never ended. A turn of huge limits
// (1e15 rad: a ulp of 0.125 rad) can miss the pose: Robot::ik measures the turned row's
// error and keeps q where that is over the tolerance.
inline double nearest_turn(double q, double s, double lo, double hi) {
  const double least = std::ceil((lo - q) / kTurn), most = std::floor((hi - q) / kTurn);
  const double wanted = std::round((s - q) / kTurn);
  if (!(std::isfinite(least) && std::isfinite(most) && std::isfinite(wanted))) return q;
  const double centre = std::min(most, std::max(least, wanted));
  double best = q;
  for (int offset = -1; offset <= 1; ++offset) {
    const double v = q + (centre + offset) * kTurn;
    if (v >= lo && v <= hi && std::abs(v - s) < std::abs(best - s)) best = v;
  }
  return best;
}

// q + step for a bounded coordinate in [lo, hi]: clamped, or for a periodic one
// (periodic_entries) that the step takes past a limit, a turn back where that is inside.
// A step of more than a turn past a limit (an LM step along a joint whose column is
// small, as a short link's: up to 1 / (2 sqrt(mu)) rad, 5e3 at mu's floor) takes the
// turns that bring it inside, and the result is clamped whatever the rounding: one turn
// alone left it outside the limits, and the chain path, which clamps nothing after, then
// returned OK rows outside them.
inline double wrapped_step(double q, double step, double lo, double hi, bool periodic) {
  double v = q + step;
  if (periodic && std::isfinite(v)) {
    if (v < lo) {
      v += kTurn;
      if (v < lo) v = lo + kTurn + std::fmod(v - lo, kTurn);  // in (lo, lo + 2 pi]
    } else if (v > hi) {
      v -= kTurn;
      if (v > hi) v = hi - kTurn + std::fmod(v - hi, kTurn);  // in [hi - 2 pi, hi)
    }
  }
  return std::min(hi, std::max(lo, v));
}

// Whether the active set holds a coordinate: on a limit with the step pushing outward, and
// (a periodic one) no turn back inside the limits.
inline bool held_at_limit(double q, double step, double lo, double hi, bool periodic) {
  if (q <= lo && step < 0.0) return !(periodic && q + step + kTurn <= hi);
  if (q >= hi && step > 0.0) return !(periodic && q + step - kTurn >= lo);
  return false;
}

// One target: Levenberg-Marquardt from the seed, then from random starts, until the error
// norm is under the tolerance or the budget is spent. Returns the status; q holds the best.
Status solve_one(Task& task, const IKOptions& opt, const std::uint8_t* periodic, Starts& starts,
                 VectorXd& q_best, double& best_norm, std::int32_t& iterations, std::int32_t& attempts) {
  const ModelImpl& impl = task.impl;
  const pn::Model& model = impl.model;
  const Index nv = model.nv;
  const Index rows = 6 + task.eq_rows;
  VectorXd err(rows), err_trial(rows);
  MatrixXd jac(rows, nv), jac_trial(rows, nv);
  MatrixXd hessian(nv, nv);
  VectorXd gradient(nv), step(nv), q(model.nq), q_trial(model.nq), tangent(nv);
  Eigen::LDLT<MatrixXd> ldlt(nv);
  const double tol2 = opt.tolerance * opt.tolerance;
  double best = std::numeric_limits<double>::infinity();
  iterations = 0;
  attempts = 0;
  for (int attempt = 0; attempt <= opt.restarts; ++attempt) {
    ++attempts;
    starts.at(attempt, q, tangent);
    impl.clamp(q);
    double cost = task.evaluate(q, err, jac);
    Damping damping;
    int stalls = 0;
    for (int it = 0; it < opt.max_iterations && cost > tol2 && std::isfinite(cost); ++it) {
      if ((it & 63) == 63 && cancel_requested(opt.cancel)) break;  // a long start is cancelled too
      ++iterations;
      hessian.noalias() = jac.transpose() * jac;
      gradient.noalias() = jac.transpose() * err;
      // The floor keeps J^T W J + lambda I positive definite whatever J's rank.
      const double lambda = damping.lambda(opt.damping, cost);
      hessian.diagonal().array() += lambda;
      ldlt.compute(hessian);
      step = -ldlt.solve(gradient);
      // Joints on a limit that the step pushes outward are held there (an active set), so
      // the other joints take the step instead of a clamped one that goes nowhere.
      bool held = false;
      for (Index v = 0; v < nv; ++v) {
        const Index k = impl.v_to_q[static_cast<std::size_t>(v)];
        if (k < 0) continue;
        if (held_at_limit(q[k], step[v], impl.lower[k], impl.upper[k], periodic[k] != 0)) {
          hessian.row(v).setZero();
          hessian.col(v).setZero();
          hessian(v, v) = 1.0;
          gradient[v] = 0.0;
          held = true;
        }
      }
      if (held) {
        ldlt.compute(hessian);
        step = -ldlt.solve(gradient);
      }
      pn::integrate(model, q, step, q_trial);
      for (Index v = 0; v < nv; ++v) {  // a periodic joint past a limit: a turn back inside
        const Index k = impl.v_to_q[static_cast<std::size_t>(v)];
        if (k >= 0 && periodic[k])
          q_trial[k] = wrapped_step(q[k], step[v], impl.lower[k], impl.upper[k], true);
      }
      impl.clamp(q_trial);
      const double trial = task.evaluate(q_trial, err_trial, jac_trial);
      if (trial < cost) {
        // A start that creeps (a local minimum, or a target out of reach) gives way.
        stalls = (trial > kStallRatio * cost && cost > kStallFloor) ? stalls + 1 : 0;
        q.swap(q_trial);
        err = err_trial;
        jac.swap(jac_trial);
        damping.accepted(Damping::gain(cost, trial, step, gradient, lambda));
        cost = trial;
        if (stalls >= kStallSteps) break;
      } else if (!damping.rejected()) {
        break;  // stalled (a local minimum or a limit corner): restart
      }
    }
    // The first start always sets q_best: a cost that is never finite (a target near
    // 1e200) must not leave it holding another row's values (or none).
    if (attempt == 0 || cost < best) {
      best = cost;
      q_best = q;
    }
    if (best <= tol2 || cancel_requested(opt.cancel)) break;
    for (Index i = 0; i < model.nq; ++i) {
      if (on_a_limit(impl, task.moves, periodic, q, i)) {
        starts.avoid(attempt, i, q[i], kAvoidShare * (impl.upper[i] - impl.lower[i]));
        break;
      }
    }
  }
  best_norm = std::sqrt(best);
  return final_status(impl, task.moves, periodic, q_best, best, tol2);
}

// The IK of a frame carried by a chain of the chain kernels (chain.hpp) whose joints all
// have one coordinate (revolute with limits or prismatic: q + dq is the integration), with
// no equality rows: the same Levenberg-Marquardt as solve_one, on the chain's columns only
// (the others are zero in J, so their step is zero there too), in storage of the chain's
// size: one chain_point per evaluation instead of Pinocchio's frame Jacobian over the
// whole model, a Cholesky of the small system instead of a dynamic LDLT, and the sizes
// of the common arms (6 and 7 joints) fixed at compile time, so that Eigen unrolls them.
bool chain_ik_fits(const Chain* chain, const IKOptions& opt) {
  if (chain == nullptr || opt.eq_rows != 0 || chain->joints.empty() ||
      chain->joints.size() > kChainPointJoints)
    return false;
  for (const ChainJoint& j : chain->joints)
    if (j.motion >= Motion::kUnboundedX && j.motion <= Motion::kUnboundedAxis) return false;
  return true;
}

// log3(r) and its angle, for a rotation r (r_goal^T R of two rotations). Pinocchio's log3
// evaluates every case (three near-pi candidates, acos, sin) to stay branch-free for its
// code generators; here the common case costs one atan2, and an angle within 1.4e-4 rad of pi
// takes Pinocchio's own. r is first re-orthonormalised, as Pinocchio does. `cot_half` gets
// cot(theta / 2) = sin / (1 - cos) from the same sine and cosine (for rotation_jlog), NaN
// on the near-pi branch.
Vector3d rotation_log(const Matrix3d& r, double& theta, double& cot_half) {
  cot_half = std::numeric_limits<double>::quiet_NaN();
  Matrix3d m;
  m.col(0) = r.col(0) / r.col(0).norm();
  m.col(1) = r.col(1) / r.col(1).norm();
  m.col(2) = m.col(0).cross(m.col(1));
  m.col(0) = m.col(1).cross(m.col(2));
  const double cos_value = 0.5 * (m.trace() - 1.0);
  if (!(cos_value > -1.0 + 1e-8)) return pn::log3(r, theta);  // near pi (or not finite)
  // sin(theta) axis = the antisymmetric part of m.
  const Vector3d a(0.5 * (m(2, 1) - m(1, 2)), 0.5 * (m(0, 2) - m(2, 0)), 0.5 * (m(1, 0) - m(0, 1)));
  const double a2 = a.squaredNorm();
  const double sin_value = std::sqrt(a2);
  theta = std::atan2(sin_value, cos_value);
  // sin / (1 - cos), or (1 + cos) / sin where 1 - cos would lose its digits (a small angle):
  // the two are equal, and each is exact to rounding on its side of cos = 0.
  cot_half = cos_value > 0.0 ? (1.0 + cos_value) / sin_value : sin_value / (1.0 - cos_value);
  // theta / sin(theta): its series near 0, where the quotient loses its digits.
  const double scale = a2 < 1e-8 ? 1.0 + a2 / 6.0 + a2 * a2 * (3.0 / 40.0) : theta / sin_value;
  return scale * a;
}

// log3's right Jacobian Jlog3 at (theta, log) (Pinocchio's Jlog3: alpha log log^T + diag I
// + [log]x / 2), from rotation_log's cot(theta / 2) instead of a new sincos of theta. Below
// kSeries rad, alpha = 1 / theta^2 - cot(theta / 2) / (2 theta) cancels two terms of size
// 1 / theta^2 to give ~1/12: there its series (error below theta^6 / 1e6) is used instead.
// Pinocchio switches to its series only below eps^(1/3) (6e-6 rad), and above that reads
// 1 - cos(theta) (~theta^2 / 2, of absolute error eps): its alpha is off by up to ~1e4
// near 1e-5 rad (the Jacobian's entry by ~1e-6), where this one's is within 1e-7.
void rotation_jlog(double theta, double cot_half, const Vector3d& log, Matrix3d& jlog) {
  if (!std::isfinite(cot_half)) {  // the near-pi branch of rotation_log
    pn::Jlog3(theta, log, jlog);
    return;
  }
  constexpr double kSeries = 1e-4;
  const double t2 = theta * theta;
  double alpha, diag;
  if (theta < kSeries) {
    alpha = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
    diag = 1.0 - t2 / 12.0 - t2 * t2 / 720.0;
  } else {
    alpha = 1.0 / t2 - cot_half / (2.0 * theta);
    diag = 0.5 * theta * cot_half;
  }
  jlog.noalias() = alpha * log * log.transpose();
  jlog.diagonal().array() += diag;
  const Vector3d half = 0.5 * log;
  jlog(0, 1) -= half[2];
  jlog(0, 2) += half[1];
  jlog(1, 0) += half[2];
  jlog(1, 2) -= half[0];
  jlog(2, 0) -= half[1];
  jlog(2, 1) += half[0];
}

constexpr int kChainDof = static_cast<int>(kChainPointJoints);

template <int N>
struct ChainSolver {
  using Matrix = Eigen::Matrix<double, N, N, 0, N == Eigen::Dynamic ? kChainDof : N,
                               N == Eigen::Dynamic ? kChainDof : N>;
  using Vector = Eigen::Matrix<double, N, 1, 0, N == Eigen::Dynamic ? kChainDof : N, 1>;
  using Jacobian = Eigen::Matrix<double, 6, N, 0, 6, N == Eigen::Dynamic ? kChainDof : N>;

  const Chain& chain;
  bool pose;
  Vector3d p_goal;
  Matrix3d r_goal;
  Vector6 sqrt_w;
  // The reach bound (reach_bound): no q puts the frame's origin farther than reach_radius
  // [m] from reach_center; infinite when a weight is zero or a prismatic joint is unbounded.
  Vector3d reach_center = Vector3d::Zero();
  double reach_radius = std::numeric_limits<double>::infinity();
  double reach_weight = 0.0;  // sqrt of the least position weight
  bool unit_weights = false;  // every row's weight is 1 (the default): no scaling to do

  // What one chain_point gives at a configuration, and the rotation error's log3 and
  // angle: the error at once, the Jacobian later from the same numbers (jacobian), only for
  // a configuration the loop keeps. A rejected trial and a start's last point (the one that
  // meets the tolerance) need no Jacobian: their Jlog3 and products are not computed.
  struct Point {
    Matrix3d rotation;
    Vector3d log;
    double theta = 0.0;
    double cot_half = 0.0;  // cot(theta / 2), rotation_log's
    double columns[6 * kChainPointJoints];
  };

  // The weighted error (6) at q (nq values), as Task::evaluate's; returns its squared norm.
  double error(const VectorXd& q, Point& at, Vector6& err) const {
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> rot;
    Vector3d p;
    chain_point(chain, q.data(), rot.data(), p.data(), at.columns);
    err.head<3>() = p - p_goal;
    if (pose) {
      at.rotation = rot;
      at.log = rotation_log(r_goal.transpose() * at.rotation, at.theta, at.cot_half);
      err.tail<3>() = at.log;
    } else {
      err.tail<3>().setZero();
    }
    if (!unit_weights) err.array() *= sqrt_w.array();
    return err.squaredNorm();
  }

  // The weighted Jacobian (6 x joints) of error's point, as Task::evaluate's.
  void jacobian(const Point& at, Jacobian& jac) const {
    const Eigen::Map<const Jacobian> cols(at.columns, 6, jac.cols());
    jac.template topRows<3>() = cols.template topRows<3>();
    if (pose) {
      Matrix3d jlog;
      rotation_jlog(at.theta, at.cot_half, at.log, jlog);
      jac.template bottomRows<3>().noalias() =
          (jlog * at.rotation.transpose()) * cols.template bottomRows<3>();
    } else {
      jac.template bottomRows<3>().setZero();
    }
    if (!unit_weights) jac = sqrt_w.asDiagonal() * jac;
  }

  // Whether the goal's position lies provably beyond the reach bound: every q then has a
  // weighted error above the tolerance (each position row weighs at least reach_weight).
  // The margin covers the rounding of the chain's products (a relative 1e3 epsilon).
  bool beyond_reach(double tolerance) const {
    if (!std::isfinite(reach_radius)) return false;
    const double distance = (p_goal - reach_center).norm();
    const double margin =
        1e3 * std::numeric_limits<double>::epsilon() * (reach_center.norm() + reach_radius + 1.0);
    return reach_weight * (distance - reach_radius - margin) > tolerance;
  }

  // step = -h^-1 g by Cholesky (h is J^T J plus a positive damping: positive definite),
  // or Eigen's LDLT of h where rounding leaves a pivot that is not positive. Reads h's
  // lower triangle only (Eigen's LDLT too: its default is Lower).
  static void solve(const Matrix& h, const Vector& g, Vector& step) {
    const Index n = N == Eigen::Dynamic ? h.rows() : Index{N};
    Matrix l = h;
    double inverse[kChainPointJoints];  // 1 / L's diagonal: one division a column, not a row
    for (Index j = 0; j < n; ++j) {
      double d = l(j, j);
      for (Index k = 0; k < j; ++k) d -= l(j, k) * l(j, k);
      if (!(d > 0.0)) {
        step = -Eigen::LDLT<Matrix>(h).solve(g);
        return;
      }
      const double inv = 1.0 / std::sqrt(d);
      inverse[j] = inv;
      for (Index i = j + 1; i < n; ++i) {
        double v = l(i, j);
        for (Index k = 0; k < j; ++k) v -= l(i, k) * l(j, k);
        l(i, j) = v * inv;
      }
    }
    for (Index i = 0; i < n; ++i) {  // L y = g, then L^T x = y; step = -x
      double v = g[i];
      for (Index k = 0; k < i; ++k) v -= l(i, k) * step[k];
      step[i] = v * inverse[i];
    }
    for (Index i = n - 1; i >= 0; --i) {
      double v = step[i];
      for (Index k = i + 1; k < n; ++k) v -= l(k, i) * step[k];
      step[i] = v * inverse[i];
    }
    step = -step;
  }

  Status run(const ModelImpl& impl, const std::uint8_t* moves, const std::uint8_t* periodic,
             const IKOptions& opt, Starts& starts, VectorXd& q_best,
             double& best_norm, std::int32_t& iterations, std::int32_t& attempts) {
    const pn::Model& model = impl.model;
    const Index nv = model.nv;
    // Fixed at compile time for the 6- and 7-joint arms: the loops below unroll.
    const Index n = N == Eigen::Dynamic ? static_cast<Index>(chain.joints.size()) : Index{N};
    Index iq[kChainPointJoints];
    bool limited[kChainPointJoints];
    bool turns[kChainPointJoints];  // periodic_entries'
    for (Index k = 0; k < n; ++k) {
      iq[k] = static_cast<Index>(chain.joints[static_cast<std::size_t>(k)].iq);
      limited[k] = impl.bounded[static_cast<std::size_t>(iq[k])] != 0;
      turns[k] = periodic[iq[k]] != 0;
    }
    Vector6 err, err_trial;
    Jacobian jac(6, n);
    Point points[2];  // at q and at q_trial, swapped by pointer
    Point* here = &points[0];
    Point* there = &points[1];
    Matrix hessian = Matrix::Zero(n, n);  // the upper triangle is never read
    Vector gradient(n), step(n);
    VectorXd q(model.nq), q_trial(model.nq), tangent(nv);
    const double tol2 = opt.tolerance * opt.tolerance;
    double best = std::numeric_limits<double>::infinity();
    iterations = 0;
    attempts = 0;
    // A goal beyond the reach bound is out of reach whatever the start: its first start's
    // error is reported, and no iteration is spent on it.
    const bool beyond = beyond_reach(opt.tolerance);
    const int restarts = beyond ? 0 : opt.restarts;
    const int max_iterations = beyond ? 0 : opt.max_iterations;
    for (int attempt = 0; attempt <= restarts; ++attempt) {
      ++attempts;
      starts.at(attempt, q, tangent);  // the same starts as solve_one's
      impl.clamp(q);
      q_trial = q;
      double cost = error(q, *here, err);
      bool stale = true;  // jac is not yet here's
      Damping damping;
      int stalls = 0;
      for (int it = 0; it < max_iterations && cost > tol2 && std::isfinite(cost); ++it) {
        if ((it & 63) == 63 && cancel_requested(opt.cancel)) break;
        ++iterations;
        if (stale) {
          jacobian(*here, jac);
          stale = false;
        }
        // J^T J's lower triangle only: solve (and its LDLT fallback) reads no other entry.
        for (Index j = 0; j < n; ++j) {
          for (Index i = j; i < n; ++i) hessian(i, j) = jac.col(i).dot(jac.col(j));
          gradient[j] = jac.col(j).dot(err);
        }
        const double lambda = damping.lambda(opt.damping, cost);
        hessian.diagonal().array() += lambda;
        solve(hessian, gradient, step);
        bool held = false;  // solve_one's active set
        for (Index k = 0; k < n; ++k) {
          if (!limited[k]) continue;
          if (held_at_limit(q[iq[k]], step[k], impl.lower[iq[k]], impl.upper[iq[k]], turns[k])) {
            hessian.row(k).setZero();
            hessian.col(k).setZero();
            hessian(k, k) = 1.0;
            gradient[k] = 0.0;
            held = true;
          }
        }
        if (held) solve(hessian, gradient, step);
        for (Index k = 0; k < n; ++k) {  // q + step, clamped: the joints' own integration
          q_trial[iq[k]] = limited[k] ? wrapped_step(q[iq[k]], step[k], impl.lower[iq[k]], impl.upper[iq[k]], turns[k])
                                      : q[iq[k]] + step[k];
        }
        const double trial = error(q_trial, *there, err_trial);
        if (trial < cost) {
          stalls = (trial > kStallRatio * cost && cost > kStallFloor) ? stalls + 1 : 0;
          q.swap(q_trial);
          err = err_trial;
          std::swap(here, there);
          stale = true;
          damping.accepted(Damping::gain(cost, trial, step, gradient, lambda));
          cost = trial;
          for (Index k = 0; k < n; ++k) q_trial[iq[k]] = q[iq[k]];
          if (stalls >= kStallSteps) break;
        } else if (!damping.rejected()) {
          break;
        }
      }
      if (attempt == 0 || cost < best) {
        best = cost;
        q_best = q;
      }
      if (best <= tol2 || cancel_requested(opt.cancel)) break;
      for (Index k = 0; k < n; ++k) {
        const Index i = iq[k];
        if (on_a_limit(impl, moves, periodic, q, i)) {
          starts.avoid(attempt, i, q[i], kAvoidShare * (impl.upper[i] - impl.lower[i]));
          break;
        }
      }
    }
    best_norm = std::sqrt(best);
    if (beyond) return OUT_OF_REACH;  // even where the start rests on a limit
    return final_status(impl, moves, periodic, q_best, best, tol2);
  }
};

// One thread's chain solver, of the chain's size.
class ChainIK {
 public:
  ChainIK(const Chain& chain, const ModelImpl& impl, const IKOptions& opt, const Vector6& sqrt_w) {
    const std::size_t n = chain.joints.size();
    const auto make = [&](auto& solver) {
      using Solver = typename std::decay_t<decltype(solver)>::element_type;
      solver.reset(new Solver{chain, opt.pose, Vector3d::Zero(), Matrix3d::Identity(), sqrt_w});
      reach_bound(chain, impl, solver->reach_center, solver->reach_radius);
      solver->reach_weight = std::min({sqrt_w[0], sqrt_w[1], sqrt_w[2]});
      solver->unit_weights = (sqrt_w.array() == 1.0).all();
      if (!(solver->reach_weight > 0.0)) solver->reach_radius = std::numeric_limits<double>::infinity();
    };
    if (n == 6)
      make(six_);
    else if (n == 7)
      make(seven_);
    else
      make(any_);
  }

  // A sphere that holds the frame's origin for every q inside the limits: the chain's
  // origin is t_1 + R_1 M_1(q_1) (t_2 + R_2 M_2(q_2) (... t_f)) with t_k, R_k the joints'
  // placements and t_f the frame's. Read from the tip: a prismatic motion adds at most its
  // largest |q| times its axis's length (infinite for one without limits), a revolute one
  // scales a length by at most rotation_gain(axis) (1 for a unit axis), and a placement adds
  // |t_k| after scaling by at most matrix_gain(R_k) (1 for a rotation, to rounding). A
  // pinocchio.Model built by hand may hold axes that are not of unit length (Arm.from_model
  // keeps them, and the kernels move by them as Pinocchio does) or placement rotations off
  // orthonormal by the 1e-9 that check_model allows: the bound holds for those too.
  static void reach_bound(const Chain& chain, const ModelImpl& impl, Vector3d& center, double& radius) {
    const auto length = [](const double* p) { return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]); };
    const double* first = chain.joints.front().placement.p;
    center = Vector3d(first[0], first[1], first[2]);
    radius = length(chain.frame.p);
    for (std::size_t k = chain.joints.size(); k-- > 0;) {
      const ChainJoint& joint = chain.joints[k];
      if (joint.motion >= Motion::kPrismaticX) {
        const auto i = static_cast<Index>(joint.iq);
        if (!impl.bounded[joint.iq]) {
          radius = std::numeric_limits<double>::infinity();
          return;
        }
        radius += std::max(std::abs(impl.lower[i]), std::abs(impl.upper[i])) * length(joint.axis);
      } else {
        radius *= rotation_gain(length(joint.axis));
      }
      radius *= matrix_gain(joint.placement);
      if (k > 0) radius += length(joint.placement.p);
    }
    if (!std::isfinite(radius)) radius = std::numeric_limits<double>::infinity();
  }

  // An upper bound on |R x| / |x| for a placement's R: sqrt of the largest absolute row sum
  // of R^T R (that sum bounds R^T R's largest eigenvalue); 1 for the identity.
  static double matrix_gain(const Rigid& placement) {
    if (!placement.rotates) return 1.0;
    const double* r = placement.r;
    double most = 0.0;
    for (int i = 0; i < 3; ++i) {
      double sum = 0.0;
      for (int j = 0; j < 3; ++j)
        sum += std::abs(r[i] * r[j] + r[3 + i] * r[3 + j] + r[6 + i] * r[6 + j]);
      most = std::max(most, sum);
    }
    return std::sqrt(most);
  }

  // An upper bound on |M x| / |x| for the revolute motion M = c I + s [a]x + (1 - c) a a^T
  // of an axis a of length `norm` (any angle): M is a rotation about a / norm plus
  // s (norm - 1) [u]x and (1 - c) (norm^2 - 1) u u^T, so 1 + |norm - 1| + 2 |norm^2 - 1|.
  static double rotation_gain(double norm) {
    if (norm == 1.0) return 1.0;
    return 1.0 + std::abs(norm - 1.0) + 2.0 * std::abs(norm * norm - 1.0);
  }

  Status solve(const Vector3d& p_goal, const Matrix3d& r_goal, const ModelImpl& impl,
               const std::uint8_t* moves, const std::uint8_t* periodic, const IKOptions& opt, Starts& starts,
               VectorXd& q_best, double& best_norm, std::int32_t& iterations, std::int32_t& attempts) {
    const auto run = [&](auto& solver) {
      solver.p_goal = p_goal;
      solver.r_goal = r_goal;
      return solver.run(impl, moves, periodic, opt, starts, q_best, best_norm, iterations, attempts);
    };
    return six_ ? run(*six_) : seven_ ? run(*seven_) : run(*any_);
  }

  // The squared weighted error at q (nq values) of the target solve was last given.
  double error(const VectorXd& q) const {
    const auto at = [&](const auto& solver) {
      typename std::decay_t<decltype(solver)>::Point point;
      Vector6 err;
      return solver.error(q, point, err);
    };
    return six_ ? at(*six_) : seven_ ? at(*seven_) : at(*any_);
  }

 private:
  std::unique_ptr<ChainSolver<6>> six_;
  std::unique_ptr<ChainSolver<7>> seven_;
  std::unique_ptr<ChainSolver<Eigen::Dynamic>> any_;
};

// The frame's placement from the joints that carry it only (a hand's fingers, a second
// arm cost nothing), by the step of Pinocchio's forwardKinematics, inlined here.
const pn::SE3& frame_placement(const pn::Model& model, pn::Data& data, pn::FrameIndex frame,
                               const Eigen::Map<const VectorXd>& q) {
  using Step = pn::impl::ForwardKinematicZeroStep<double, 0, pn::JointCollectionDefaultTpl,
                                                  Eigen::Map<const VectorXd>>;
  const auto& f = model.frames[frame];
  const auto& support = model.supports[f.parentJoint];
  for (std::size_t k = 1; k < support.size(); ++k) {
    const auto j = support[k];
    Step::run(model.joints[j], data.joints[j], typename Step::ArgsType(model, data, q));
  }
  data.oMf[frame] = data.oMi[f.parentJoint] * f.placement;
  return data.oMf[frame];
}

// A chain kernel over n rows (per_row outputs each): on this thread alone for small
// batches (no thread count to read), else split over the cores. Returns the first row
// holding a non-finite number, or n (each piece reports its own first, the least is kept).
// A large output is streamed only where its memory was written before (stream_into: a fresh
// one takes ordinary stores, common/stream.hpp says why), as the D-H and cucumber batches.
template <class Kernel>
std::size_t run_chain(const Chain& chain, Kernel kernel, const double* q, std::size_t n,
                      double* out, std::size_t per_row, Cancel* cancel) {
  const bool stream = stream_into(out, n * per_row);
  if (n < 2 * kGrainChain) return kernel(chain, q, n, out, stream);
  FirstRow bad(n);
  parallel_for(n, kGrainChain, [&](std::size_t lo, std::size_t hi) {
    const std::size_t row = kernel(chain, q + chain.nq * lo, hi - lo, out + per_row * lo, stream);
    if (row < hi - lo) bad.report(lo + row);
  }, cancel);
  return bad.get();
}

}  // namespace

std::size_t Robot::fk(std::size_t frame, const double* q, std::size_t n, double* out,
                      Cancel* cancel) const {
  const ModelImpl& impl = *impl_;
  if (const Chain* chain = impl.chain(frame)) return run_chain(*chain, chain_fk, q, n, out, 16, cancel);
  const auto nq = static_cast<std::size_t>(impl.model.nq);
  FirstRow bad(n);
  parallel_for(n, kGrainKinematics, [&](std::size_t lo, std::size_t hi) {
    pn::Data& data = thread_data(impl);
    for (std::size_t i = lo; i < hi; ++i) {
      if (!all_finite(q + i * nq, nq)) bad.report(i);
      const Eigen::Map<const VectorXd> qi(q + i * nq, static_cast<Index>(nq));
      write_pose(frame_placement(impl.model, data, frame, qi), out + 16 * i);
    }
  }, cancel);
  return bad.get();
}

std::size_t Robot::jacobian(std::size_t frame, const double* q, std::size_t n, double* out,
                            Cancel* cancel) const {
  const ModelImpl& impl = *impl_;
  if (const Chain* chain = impl.chain(frame))
    return run_chain(*chain, chain_jacobian, q, n, out, 6 * chain->nv, cancel);
  const auto nq = static_cast<std::size_t>(impl.model.nq);
  const auto nv = static_cast<std::size_t>(impl.model.nv);
  FirstRow bad(n);
  parallel_for(n, kGrainKinematics, [&](std::size_t lo, std::size_t hi) {
    pn::Data& data = thread_data(impl);
    Matrix6x jac(6, static_cast<Index>(nv));
    for (std::size_t i = lo; i < hi; ++i) {
      if (!all_finite(q + i * nq, nq)) bad.report(i);
      const Eigen::Map<const VectorXd> qi(q + i * nq, static_cast<Index>(nq));
      jac.setZero();
      pn::computeFrameJacobian(impl.model, data, qi, frame, pn::LOCAL_WORLD_ALIGNED, jac);
      Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>>(out + i * 6 * nv, 6,
                                                                            static_cast<Index>(nv)) = jac;
    }
  }, cancel);
  return bad.get();
}

std::shared_ptr<const SeedBank> Robot::seed_bank(std::size_t frame, std::size_t size,
                                                 std::uint64_t seed, Cancel* cancel) const {
  for (const auto& slot : banks_->slots) {
    const BankEntry* entry = slot.load(std::memory_order_acquire);
    if (entry != nullptr && entry->frame == frame && entry->size == size && entry->seed == seed)
      return entry->bank;
  }
  const ModelImpl& impl = *impl_;
  const auto nq = static_cast<std::size_t>(impl.model.nq);
  // The random starts' sampling, from a stream of its own: (seed, a constant) through splitmix64.
  SplitMix rng{seed ^ 0x5EEDBA4C5EEDBA4Cull};
  std::vector<double> q(size * nq), poses(size * 16);
  VectorXd one(static_cast<Index>(nq)), tangent(impl.model.nv);
  for (std::size_t i = 0; i < size; ++i) {
    // A large bank takes a second or more: Ctrl-C stops it (about every 4096 entries).
    if ((i & 4095) == 4095 && cancel_requested(cancel)) return nullptr;
    Starts::random_configuration(impl, rng, one, tangent, Starts::kBankSpan);
    impl.clamp(one);
    std::copy(one.data(), one.data() + nq, &q[i * nq]);
  }
  fk(frame, q.data(), size, poses.data(), cancel);
  if (cancel_requested(cancel)) return nullptr;  // the poses are not all there
  auto bank = std::make_shared<const SeedBank>(SeedBank::make(q, poses, size, nq));
  auto* mine = new BankEntry{frame, size, seed, bank};
  for (auto& slot : banks_->slots) {
    const BankEntry* expected = nullptr;
    if (slot.compare_exchange_strong(expected, mine, std::memory_order_acq_rel)) return bank;
    // Another thread kept one here first: its bank if it is the same (the same bits).
    if (expected->frame == frame && expected->size == size && expected->seed == seed) {
      delete mine;
      return expected->bank;
    }
  }
  delete mine;  // every slot is taken: this call's own
  return bank;
}

namespace {

// The starts a target has after the caller's seed (when it gave one): 1 + restarts less it.
int opt_starts(const IKOptions& options, bool seeded) {
  const long long total = 1LL + std::max(0, options.restarts) - (seeded ? 1 : 0);
  return static_cast<int>(std::min<long long>(total, SeedBank::kMostPicks));
}

// The seed bank's metric (seed_bank.hpp) for these options.
BankMetric bank_metric(const SeedBank& bank, const IKOptions& options) {
  BankMetric m;
  const auto& w = options.weights;
  double largest = 0.0;
  for (int k = 0; k < (options.pose ? 6 : 3); ++k) largest = std::max(largest, w[static_cast<std::size_t>(k)]);
  if (!(largest > 0.0)) largest = 1.0;
  m.grid = true;
  for (std::size_t a = 0; a < 3; ++a) {
    m.position[a] = w[a] / largest * bank.inv_reach2;
    m.grid = m.grid && w[a] > 0.0;
  }
  if (options.pose) {
    const double half = 0.5 * (w[3] + w[4] + w[5]);
    for (std::size_t c = 0; c < 3; ++c) m.column[c] = std::max(0.0, half - w[3 + c]) / largest / 8.0;
  }
  return m;
}

}  // namespace

void Robot::ik(std::size_t frame, const double* targets, std::size_t n, const double* seeds,
               std::size_t seed_rows, const IKOptions& options, double* q_out,
               std::int8_t* status_out, double* error_out, std::int32_t* iterations_out,
               std::int32_t* attempts_out) const {
  const ModelImpl& impl = *impl_;
  const auto nq = static_cast<std::size_t>(impl.model.nq);
  const std::size_t width = options.pose ? 16 : 3;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Chain* chain = impl.chain(frame);
  const bool on_chain = chain_ik_fits(chain, options);
  const std::vector<std::uint8_t> moves =
      moving_entries(impl.model, static_cast<pn::FrameIndex>(frame), options.eq_a, options.eq_rows);
  const std::vector<std::uint8_t> periodic = periodic_entries(impl, options.eq_a, options.eq_rows);
  // Built (or found) here, before the threads start: they only read it.
  // None when no row takes a bank start (the caller's seeds and no restarts: a tracking
  // loop's), so that such a call never pays for building one.
  const bool banked = options.seed_bank > 0 && n > 0 && opt_starts(options, seeds != nullptr) > 0;
  const std::shared_ptr<const SeedBank> bank =
      banked ? seed_bank(frame, static_cast<std::size_t>(options.seed_bank), options.seed, options.cancel)
             : nullptr;
  if (banked && !bank) return;  // cancelled: the binding raises
  const BankMetric metric = bank ? bank_metric(*bank, options) : BankMetric{};
  const int bank_starts = std::min(IKOptions::kBankStarts, SeedBank::kMostPicks);
  parallel_for(n, kGrainIK, [&](std::size_t lo, std::size_t hi) {
    // A thread of this call builds no pinocchio::Data (~20 us) when the chain solver runs.
    Task task{impl, on_chain ? nullptr : &thread_data(impl), frame, options.pose, Vector3d::Zero(), Matrix3d::Identity(),
              Vector6::Zero(), Matrix6x::Zero(6, impl.model.nv), options.eq_a, options.eq_b,
              options.eq_rows, moves.data()};
    for (int k = 0; k < 6; ++k) task.sqrt_w[k] = std::sqrt(options.weights[static_cast<std::size_t>(k)]);
    std::unique_ptr<ChainIK> fast;
    if (on_chain) fast = std::make_unique<ChainIK>(*chain, impl, options, task.sqrt_w);
    // A position target has no rotation rows (Task::evaluate zeroes them): no weights to clear.
    VectorXd seed_q(static_cast<Index>(nq)), q_best(static_cast<Index>(nq)), q_turned(static_cast<Index>(nq));
    VectorXd err_turned(6 + std::max(options.eq_rows, 0));
    MatrixXd jac_turned(6 + std::max(options.eq_rows, 0), impl.model.nv);
    std::int32_t picks[SeedBank::kMostPicks];
    for (std::size_t i = lo; i < hi; ++i) {
      if (cancel_requested(options.cancel)) return;  // the binding raises: these rows are dropped
      const double* t = targets + i * width;
      double* qi = q_out + i * nq;
      iterations_out[i] = 0;
      attempts_out[i] = 0;
      const double* s = seeds == nullptr ? nullptr : seeds + (seed_rows == 1 ? 0 : i) * nq;
      // Seeds are finite (the Python layer checks them, like every value); a target is
      // a row's data: not finite, the row's status says so.
      if (!finite_row(t, width)) {
        status_out[i] = NON_FINITE;
        error_out[i] = nan;
        std::fill(qi, qi + nq, nan);
        continue;
      }
      if (options.pose) {
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) task.r_goal(r, c) = t[4 * r + c];
          task.p_goal[r] = t[4 * r + 3];
        }
      } else {
        task.p_goal = Vector3d(t[0], t[1], t[2]);
      }
      if (s != nullptr)
        seed_q = Eigen::Map<const VectorXd>(s, static_cast<Index>(nq));
      else
        seed_q = impl.neutral;
      // Each row's starts depend on (seed, the bank, the target's bits) only: the same with
      // any thread count, and the same for a target alone or anywhere in a batch.
      int picked = 0, wanted = 0;
      double rotation[9];
      const double position[3] = {task.p_goal[0], task.p_goal[1], task.p_goal[2]};
      if (bank) {
        // Only as many as there are starts after the caller's seed.
        wanted = std::min(bank_starts, opt_starts(options, s != nullptr));
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) rotation[3 * r + c] = task.r_goal(r, c);
        picked = bank->nearest(position, options.pose ? rotation : nullptr, metric,
                               std::min(wanted, Starts::kFirstPicks), picks);
      }
      Starts starts{impl,      s != nullptr || picked == 0 ? &seed_q : nullptr,
                    bank.get(), picks,
                    picked,    wanted,
                    position,  options.pose ? rotation : nullptr,
                    &metric,   SplitMix{target_seed(options.seed, t, width)}};
      double norm = nan;
      // Counted here and written once: the outputs' rows are shared memory (two threads'
      // chunks may meet in one cache line), the LM loop's counters are not.
      std::int32_t iterations = 0, attempts = 0;
      const Status code =
          fast ? fast->solve(task.p_goal, task.r_goal, impl, moves.data(), periodic.data(), options, starts,
                             q_best, norm, iterations, attempts)
               : solve_one(task, options, periodic.data(), starts, q_best, norm, iterations, attempts);
      iterations_out[i] = iterations;
      attempts_out[i] = attempts;
      status_out[i] = code;
      error_out[i] = norm;
      if (code == OK) {
        std::copy(q_best.data(), q_best.data() + nq, qi);
        if (s != nullptr) {
          bool turned = false;
          for (std::size_t k = 0; k < nq; ++k) {
            if (periodic[k] == 0) continue;
            const double v = nearest_turn(qi[k], s[k], impl.lower[static_cast<Index>(k)],
                                          impl.upper[static_cast<Index>(k)]);
            turned = turned || v != qi[k];
            qi[k] = v;
          }
          if (turned) {
            // The status and error are the returned q's: its own error, and q_best itself
            // where the turn's rounding took it over the tolerance.
            q_turned = Eigen::Map<const VectorXd>(qi, static_cast<Index>(nq));
            const double cost = fast ? fast->error(q_turned) : task.evaluate(q_turned, err_turned, jac_turned);
            if (cost <= options.tolerance * options.tolerance)
              error_out[i] = std::sqrt(cost);
            else
              std::copy(q_best.data(), q_best.data() + nq, qi);
          }
        }
      } else
        std::fill(qi, qi + nq, nan);
    }
  }, options.cancel);  // the caller polls while the other threads end their chunks
}

}  // namespace cukekin::pin

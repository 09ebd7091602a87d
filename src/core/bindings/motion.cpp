// cukekin._core.motion: whole time-optimal motions in one call (via-point plans, paths
// given by samples, retargets).
//
// Thin bindings over src/core/motion: C-contiguous float64 inputs (the Python layer
// validates values and limits), outputs made here (their length is the plan's), the GIL
// released while planning (taken back only to call a path's joints or poll for Ctrl-C:
// PLAN_STOPPED is never returned, KeyboardInterrupt is raised). A status code tells the
// Python layer which error to raise.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/tuple.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

#include "bindings/interrupt.hpp"
#include "bindings/modules.hpp"
#include "bindings/ndarray.hpp"
#include "motion/path_law.hpp"
#include "motion/stop_profile.hpp"
#include "motion/topp.hpp"
#include "motion/via_plan.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using cukekin::bindings::In;
using cukekin::bindings::require;

namespace {

using Array = nb::ndarray<nb::numpy, double>;

// A numpy array owning `values`, shape (rows, cols), or (rows,) when cols is 0.
Array to_numpy(std::vector<double>&& values, std::size_t rows, std::size_t cols) {
  auto* heap = new std::vector<double>(std::move(values));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
  const std::size_t shape[2] = {rows, cols};
  return Array(heap->data(), cols == 0 ? 1 : 2, shape, owner);
}

std::tuple<int, Array, Array, Array, Array> via_plan(In<double> knots, In<double> vmax,
                                                    In<double> amax,
                                                    std::optional<In<double>> jmax,
                                                    double period, std::size_t grid_points,
                                                    double max_samples) {
  require(knots.ndim() == 2 && knots.shape(0) >= 2, "_core.motion.via_plan: knots (K >= 2, J)");
  const std::size_t K = knots.shape(0), J = knots.shape(1);
  const auto is_vec = [J](const In<double>& v) { return v.ndim() == 1 && v.shape(0) == J; };
  require(is_vec(vmax) && is_vec(amax) && (!jmax || is_vec(*jmax)),
          "_core.motion.via_plan: limits of shape (J,)");
  const cukekin::ViaProblem problem{knots.data(), K,      J,           vmax.data(),
                                    amax.data(),  jmax ? jmax->data() : nullptr,
                                    period,       grid_points, max_samples};
  cukekin::SampledPlan plan;
  cukekin::PlanStatus status;
  cukekin::bindings::Interrupt interrupt;
  {
    cukekin::bindings::Released release;
    status = cukekin::via_plan(problem, plan, &interrupt);
  }
  interrupt.raise_if_stopped();
  const std::size_t n = status == cukekin::PlanStatus::kOk ? plan.samples : 0;
  if (n == 0) plan = cukekin::SampledPlan{};
  const std::size_t marks = plan.marks.size();
  return {static_cast<int>(status), to_numpy(std::move(plan.q), n, J),
          to_numpy(std::move(plan.dq), n, J), to_numpy(std::move(plan.ddq), n, J),
          to_numpy(std::move(plan.marks), marks, 0)};
}

using Rows = nb::ndarray<const double, nb::numpy, nb::c_contig, nb::device::cpu>;
// joints(s) -> (q, q_s, q_ss), typed in the stub.
using JointsOfPath = nb::typed<nb::callable, std::tuple<Array, Array, Array>(Array)>;

// The joints of a path given by a Python callable: joints(s (n,)) -> (q, q_s, q_ss), each
// (n, J) C-contiguous float64; called with the GIL, its exceptions pass through.
cukekin::PathJoints python_joints(const nb::callable& joints, std::size_t J) {
  return [&joints, J](const double* s, std::size_t n, double* q, double* q_s, double* q_ss,
                      double*) {
    nb::gil_scoped_acquire gil;
    std::vector<double> copy(s, s + n);
    const nb::object out = joints(to_numpy(std::move(copy), n, 0));
    const auto parts = nb::cast<std::tuple<Rows, Rows, Rows>>(out);
    double* dest[3] = {q, q_s, q_ss};
    const Rows* from[3] = {&std::get<0>(parts), &std::get<1>(parts), &std::get<2>(parts)};
    for (int k = 0; k < 3; ++k) {
      require(from[k]->ndim() == 2 && from[k]->shape(0) == n && from[k]->shape(1) == J,
              "_core.motion.path_plan: joints(s) returns (q, q_s, q_ss), each (n, J)");
      std::copy(from[k]->data(), from[k]->data() + n * J, dest[k]);
    }
  };
}

// The time-optimal law along a path given on a grid s (N,) by q_s and q_ss (N, J), fitted
// to the clock with joints(s) giving the path at the samples: (status, s, q, dq, ddq).
std::tuple<int, Array, Array, Array, Array> path_plan(In<double> s, In<double> q_s,
                                                     In<double> q_ss, In<double> vmax,
                                                     In<double> amax,
                                                     std::optional<In<double>> jmax,
                                                     double period, double max_samples,
                                                     const JointsOfPath& joints) {
  require(s.ndim() == 1 && s.shape(0) >= 2 && q_s.ndim() == 2 && q_s.shape(0) == s.shape(0),
          "_core.motion.path_plan: s (N >= 2,), q_s (N, J)");
  const std::size_t N = s.shape(0), J = q_s.shape(1);
  const auto is_vec = [J](const In<double>& v) { return v.ndim() == 1 && v.shape(0) == J; };
  require(q_ss.ndim() == 2 && q_ss.shape(0) == N && q_ss.shape(1) == J && is_vec(vmax) &&
              is_vec(amax) && (!jmax || is_vec(*jmax)),
          "_core.motion.path_plan: q_ss (N, J), limits of shape (J,)");
  const cukekin::ToppProblem topp{N,           J,           s.data(), q_s.data(), q_ss.data(),
                                  vmax.data(), amax.data(), 0.0,      0.0};
  const cukekin::PathJoints path = python_joints(joints, J);
  cukekin::bindings::Interrupt interrupt;
  const cukekin::ClockFit fit{J,      vmax.data(), amax.data(), jmax ? jmax->data() : nullptr,
                              period, max_samples, false,       &interrupt};
  cukekin::SampledPlan plan;
  cukekin::PlanStatus status = cukekin::PlanStatus::kInfeasible;
  {
    cukekin::bindings::Released release;
    std::vector<double> x(N);
    if (cukekin::topp_reachability(topp, x.data()) == cukekin::ToppStatus::kOk) {
      const cukekin::PathLaw law(std::vector<double>(s.data(), s.data() + N), x);
      cukekin::PathLaw best = law;
      if (law.finite()) status = cukekin::fit_fastest(law, path, fit, best, plan);
    }
  }
  interrupt.raise_if_stopped();
  const std::size_t n = status == cukekin::PlanStatus::kOk ? plan.samples : 0;
  if (n == 0) plan = cukekin::SampledPlan{};
  return {static_cast<int>(status), to_numpy(std::move(plan.s), n, 0),
          to_numpy(std::move(plan.q), n, J), to_numpy(std::move(plan.dq), n, J),
          to_numpy(std::move(plan.ddq), n, J)};
}

// Every joint on its jerk-limited stop at its goal, timed to arrive with the slowest (which
// takes its time-optimal one), sampled on the clock: (status, q, dq, ddq), status 0 or 2
// (more than max_samples periods).
std::tuple<int, Array, Array, Array> stop_profiles(In<double> q0, In<double> v0, In<double> a0,
                                                   In<double> goal, In<double> vmax,
                                                   In<double> amax, In<double> jmax,
                                                   double period, double max_samples) {
  const std::size_t J = q0.shape(0);
  const auto is_vec = [J](const In<double>& v) { return v.ndim() == 1 && v.shape(0) == J; };
  require(q0.ndim() == 1 && is_vec(v0) && is_vec(a0) && is_vec(goal) && is_vec(vmax) &&
              is_vec(amax) && is_vec(jmax),
          "_core.motion.stop_profiles: every argument of shape (J,)");
  std::vector<std::vector<cukekin::Segment>> profiles(J), fastest(J);
  std::vector<double> q, dq, ddq;
  std::size_t n = 0;
  int status = 0;
  {
    cukekin::bindings::Released release;
    double longest = 0.0;
    for (std::size_t j = 0; j < J; ++j) {
      fastest[j] = cukekin::stop_profile(v0.data()[j], a0.data()[j],
                                         goal.data()[j] - q0.data()[j], vmax.data()[j],
                                         amax.data()[j], jmax.data()[j]);
      longest = std::max(longest, cukekin::profile_duration(fastest[j]));
    }
    for (std::size_t j = 0; j < J; ++j) {  // every joint arrives with the slowest
      profiles[j] = cukekin::timed_profile(v0.data()[j], a0.data()[j],
                                           goal.data()[j] - q0.data()[j], vmax.data()[j],
                                           amax.data()[j], jmax.data()[j], longest,
                                           fastest[j]);
    }
    const double span = longest / period;
    if (!(span < max_samples)) {
      status = static_cast<int>(cukekin::PlanStatus::kTooLong);
    } else {
      n = static_cast<std::size_t>(std::max(1.0, std::ceil(span - 1e-12))) + 1;
      q.resize(n * J);
      dq.resize(n * J);
      ddq.resize(n * J);
      for (std::size_t j = 0; j < J; ++j) {
        cukekin::sample_profile(q0.data()[j], v0.data()[j], a0.data()[j], profiles[j],
                                goal.data()[j], period, n, J, q.data() + j, dq.data() + j,
                                ddq.data() + j);
        // Exactly the given state first (an unlimited jerk jumps ddq at once), the goal last.
        q[j] = q0.data()[j];
        dq[j] = v0.data()[j];
        ddq[j] = a0.data()[j];
        q[(n - 1) * J + j] = goal.data()[j];
        dq[(n - 1) * J + j] = ddq[(n - 1) * J + j] = 0.0;
      }
    }
  }
  return {status, to_numpy(std::move(q), n, J), to_numpy(std::move(dq), n, J),
          to_numpy(std::move(ddq), n, J)};
}

// bind_motion's body, in this file's anonymous namespace: its helpers are found before the
// kernels' names of namespace cukekin (via_plan, single...), as at global scope.
void bind(nb::module_& m) {
  m.doc() = "Compiled time-optimal motions of cukekin: via-point plans, paths, retargets.";
  m.attr("PLAN_OK") = static_cast<int>(cukekin::PlanStatus::kOk);
  m.attr("PLAN_INFEASIBLE") = static_cast<int>(cukekin::PlanStatus::kInfeasible);
  m.attr("PLAN_TOO_LONG") = static_cast<int>(cukekin::PlanStatus::kTooLong);
  m.attr("PLAN_NO_SCALE") = static_cast<int>(cukekin::PlanStatus::kNoScale);
  m.attr("PLAN_OVERFLOW") = static_cast<int>(cukekin::PlanStatus::kOverflow);
  m.attr("PLAN_STOPPED") = static_cast<int>(cukekin::PlanStatus::kStopped);
  m.def("via_plan", &via_plan, "knots"_a, "vmax"_a, "amax"_a, "jmax"_a.none(), "period"_a,
        "grid_points"_a, "max_samples"_a,
        "Time-optimal motion along the clamped cubic spline through knots (K, J), on the "
        "clock: (status, q, dq, ddq (N, J), the knots' passage times (K,)); a PLAN_* status.");
  m.def("path_plan", &path_plan, "s"_a, "q_s"_a, "q_ss"_a, "vmax"_a, "amax"_a, "jmax"_a.none(),
        "period"_a, "max_samples"_a, "joints"_a,
        "Time-optimal motion along a path given on the grid s (N,) by dq/ds and d2q/ds2 "
        "(N, J), on the clock; joints(s) -> (q, q_s, q_ss) gives the path at the samples: "
        "(status, s (n,), q, dq, ddq (n, J)); a PLAN_* status.");
  m.def("stop_profiles", &stop_profiles, "q"_a, "dq"_a, "ddq"_a, "goal"_a, "vmax"_a, "amax"_a,
        "jmax"_a, "period"_a, "max_samples"_a,
        "Every joint on its time-optimal jerk-limited stop at goal (J,), sampled on the clock: "
        "(status, q, dq, ddq (N, J)); a PLAN_* status.");
}

}  // namespace

void cukekin::bindings::bind_motion(nb::module_& m) { bind(m); }

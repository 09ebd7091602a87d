// cukekin._core.plan.plan_path: RRT-Connect and shortcutting in one compiled call.
//
// Thin: the Python layer (cukekin.collision._planner) validates the problem and builds
// the arrays; this file checks their sizes. The ends are copied first (another Python
// thread may write the caller's arrays while the plan runs without the GIL) and checked
// against the joint limits: ends outside them, non-finite or beyond +-1e6 give status 6 at
// once, and the Python layer's full checks then name the argument (its fast path for plain
// float64 ends: no array of its own, no numpy call). The GIL is released for the whole plan, which
// stops on Ctrl-C (bindings/interrupt.hpp) and at its deadline.
#include "bindings/modules.hpp"

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>

#include <cmath>
#include <cstdint>
#include <tuple>
#include <vector>

#include "bindings/interrupt.hpp"
#include "bindings/ndarray.hpp"
#include "collision/checker.hpp"
#include "common/parallel.hpp"
#include "plan/planner.hpp"

namespace nb = nanobind;

namespace cukekin::bindings {

namespace {

using Array = nb::ndarray<nb::numpy, double>;

// A (rows, n) array that owns `values` (moved in).
Array matrix(std::vector<double>&& values, std::size_t n) {
  auto* owned = new std::vector<double>(std::move(values));
  nb::capsule own(owned, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
  const std::size_t rows = n == 0 ? 0 : owned->size() / n;
  return Array(owned->data(), {rows, n}, own);
}

constexpr int kEndsOutside = 6;     // an end outside the limits, non-finite or huge
constexpr double kMaxJoint = 1e6;  // [rad or m] the largest joint value planned from or to

}  // namespace

void bind_plan(nb::module_& m) {
  m.def(
      "plan_path",
      [](const col::Checker& checker, In<double> start, In<double> goal, In<double> limit_lower,
         In<double> limit_upper, In<double> lower, In<double> upper, In<double> weights, double margin, bool self_collision, std::uint64_t seed, double step,
         std::size_t shortcuts, double search_seconds, double seconds, bool lazy) {
        const std::size_t n = start.size();
        const auto nq = static_cast<std::size_t>(checker.nq());
        require(n > 0 && goal.size() == n && lower.size() == n && upper.size() == n &&
                    limit_lower.size() == n && limit_upper.size() == n,
                "plan_path: start, goal, limit_lower, limit_upper, lower, upper are (n,)");
        require(weights.size() == (checker.arm_count() + checker.pair_count()) * n,
                "plan_path: weights is (arm_count + pair_count, n)");
        require(n == nq, "plan_path: start is (nq,), the checker's nq");
        require(step > 0 && search_seconds >= 0 && seconds >= search_seconds,
                "plan_path: step > 0, 0 <= search_seconds <= seconds");
        // The ends copied, then checked: inside the limits and within +-1e6 (NaN fails).
        std::vector<double> ends(start.data(), start.data() + n);
        ends.insert(ends.end(), goal.data(), goal.data() + n);
        for (std::size_t k = 0; k < 2 * n; ++k) {
          const double x = ends[k];
          const std::size_t i = k % n;
          if (!(x >= limit_lower.data()[i] && x <= limit_upper.data()[i] && std::abs(x) <= kMaxJoint))
            return std::make_tuple(kEndsOutside, matrix({}, n), matrix({}, n),
                                   std::make_tuple(-1.0, 0.0, 0.0, 0.0, std::size_t{0},
                                                   std::size_t{0}, std::size_t{0}, false));
        }
        plan::Problem problem;
        problem.checker = &checker;
        problem.n = n;
        problem.weights = weights.data();
        problem.margin = margin;
        problem.self = self_collision;
        problem.lower = lower.data();
        problem.upper = upper.data();
        problem.start = ends.data();
        problem.goal = ends.data() + n;
        plan::Options options;
        options.seed = seed;
        options.step = step;
        options.shortcuts = shortcuts;
        options.search_seconds = search_seconds;
        options.seconds = seconds;
        options.threads = worker_count();
        options.lazy = lazy;
        Interrupt interrupt;
        plan::Result result;
        {
          cukekin::bindings::Released release;
          result = plan::plan(problem, options, &interrupt);
        }
        interrupt.raise_if_stopped();
        const plan::Stats& s = result.stats;
        auto stats = std::make_tuple(s.first_solution, s.seconds, s.shortcut_seconds,
                                     s.verify_seconds, s.iterations, s.checks, s.nodes,
                                     s.verified);
        return std::make_tuple(static_cast<int>(result.status), matrix(std::move(result.path), n),
                               matrix(std::move(result.refused), n), stats);
      },
      nb::arg("checker"), nb::arg("start"), nb::arg("goal"), nb::arg("limit_lower"),
      nb::arg("limit_upper"), nb::arg("lower"), nb::arg("upper"),
      nb::arg("weights"),
      nb::arg("margin"), nb::arg("self_collision"), nb::arg("seed"), nb::arg("step"),
      nb::arg("shortcuts"), nb::arg("search_seconds"), nb::arg("seconds"), nb::arg("lazy"),
      "RRT-Connect from start to goal (n,) in the box [lower, upper], then shortcuts: "
      "(status 0 solved / 1 no path / 2 cancelled / 3 unverified / 4 start collides / 5 "
      "goal collides / 6 an end outside [limit_lower, limit_upper] or +-1e6, path (K, n), refused "
      "(R, n), (first_solution, seconds, shortcut_seconds, verify_seconds, iterations, "
      "checks, nodes, verified)). weights (arm_count + pair_count, n): the sweep bounds; lazy: "
      "the trees check nodes only and a path's segments are proven once found.");
}

}  // namespace cukekin::bindings

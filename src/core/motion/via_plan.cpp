#include "motion/via_plan.hpp"

#include <algorithm>
#include <cmath>

#include "motion/path_law.hpp"
#include "motion/spline.hpp"
#include "motion/topp.hpp"

namespace cukekin {
namespace {

// The times [s] the law reaches the knots: interpolated in the samples, refined by Newton.
void passage_times(const ClampedSpline& path, const PathLaw& law, SampledPlan& plan,
                   double period, const std::vector<std::size_t>& knot_index) {
  const std::size_t K = path.count();
  plan.marks.assign(K, 0.0);
  const double duration = law.duration();
  if (law.window == 0.0) {  // the knots are grid nodes: their times are the nodes'
    for (std::size_t k = 0; k < K; ++k) plan.marks[k] = law.scale * law.node_time(knot_index[k]);
  } else {
    const std::vector<double>& s_t = plan.s;
    std::size_t i = 0;
    for (std::size_t k = 0; k < K; ++k) {
      const double target = path.s()[k];
      while (i + 1 < plan.samples && s_t[i + 1] < target) ++i;
      double guess = static_cast<double>(i) * period;
      if (i + 1 < plan.samples && s_t[i + 1] > s_t[i]) {
        const double f = std::clamp((target - s_t[i]) / (s_t[i + 1] - s_t[i]), 0.0, 1.0);
        guess += f * period;
      }
      for (int step = 0; step < 4; ++step) {
        std::size_t a = 0, b = 0;
        const PathState st = law.at(guess, a, b);
        if (st.sd > 0.0) guess = std::clamp(guess - (st.s - target) / st.sd, 0.0, duration);
      }
      plan.marks[k] = guess;
    }
  }
  plan.marks.front() = 0.0;
  plan.marks.back() = duration;
}

}  // namespace

PlanStatus via_plan(const ViaProblem& p, SampledPlan& out, Cancel* cancel) {
  const std::size_t J = p.joints, K = p.count;
  const ClampedSpline path(p.knots, K, J);
  if (!path.finite()) return PlanStatus::kOverflow;
  std::vector<std::size_t> knot_index;
  const std::vector<double> grid = path.grid(p.grid_points, knot_index);
  const std::size_t N = grid.size();
  std::vector<double> q_s(N * J), q_ss(N * J), x(N);
  std::size_t seg = 0;
  for (std::size_t i = 0; i < N; ++i) {
    seg = path.segment(grid[i], seg);
    path.evaluate(grid[i], seg, nullptr, q_s.data() + i * J, q_ss.data() + i * J, nullptr);
  }
  const ToppProblem topp{N, J, grid.data(), q_s.data(), q_ss.data(), p.vmax, p.amax, 0.0, 0.0};
  if (topp_reachability(topp, x.data()) != ToppStatus::kOk) return PlanStatus::kInfeasible;
  const PathLaw law(grid, x);
  if (!law.finite()) return PlanStatus::kInfeasible;

  const PathJoints joints = [&path, J](const double* s, std::size_t n, double* q, double* qs,
                                       double* qss, double* qsss) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      k = path.segment(s[i], k);
      path.evaluate(s[i], k, q + i * J, qs + i * J, qss + i * J, qsss ? qsss + i * J : nullptr);
    }
  };
  const ClockFit fit{J, p.vmax, p.amax, p.jmax, p.period, p.max_samples, true, cancel};
  PathLaw best = law;
  const PlanStatus status = fit_fastest(law, joints, fit, best, out);
  if (status != PlanStatus::kOk) return status;
  passage_times(path, best, out, p.period, knot_index);
  for (std::size_t j = 0; j < J; ++j) {  // exactly the end knots, at rest
    const std::size_t last = (out.samples - 1) * J + j;
    out.q[j] = p.knots[j];
    out.q[last] = p.knots[(K - 1) * J + j];
    out.dq[j] = out.dq[last] = out.ddq[j] = out.ddq[last] = 0.0;
  }
  return PlanStatus::kOk;
}

}  // namespace cukekin

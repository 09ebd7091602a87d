#include "motion/via_plan.hpp"

#include <algorithm>
#include <cmath>

#include "motion/path_law.hpp"
#include "motion/spline.hpp"
#include "motion/topp.hpp"

namespace cukekin {
namespace {

constexpr double kWindows[] = {0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0};  // x amax / jmax [s]
constexpr int kRounds = 30;

struct Limits {
  const double *vmax, *amax, *jmax;  // jmax null: no jerk limit
};

// The law sampled on ticks 0..n (period apart) into plan; returns the time scale the samples
// still need (<= 1 when every limit is met at every sample and in every finite difference).
double sample(const ClampedSpline& path, const PathLaw& law, std::size_t n, double period,
              const Limits& lim, SampledPlan& plan) {
  const std::size_t J = path.joints();
  plan.samples = n + 1;
  plan.q.resize((n + 1) * J);
  plan.dq.resize((n + 1) * J);
  plan.ddq.resize((n + 1) * J);
  std::vector<double> qs(J), qss(J), qsss(J);
  std::size_t hint_a = 0, hint_b = 0, seg = 0;
  double rv = 0.0, ra = 0.0, rj = 0.0;
  for (std::size_t i = 0; i <= n; ++i) {
    const PathState st = law.at(static_cast<double>(i) * period, hint_a, hint_b);
    seg = path.segment(st.s, seg);
    double* q = plan.q.data() + i * J;
    double* dq = plan.dq.data() + i * J;
    double* ddq = plan.ddq.data() + i * J;
    path.evaluate(st.s, seg, q, qs.data(), qss.data(), qsss.data());
    for (std::size_t j = 0; j < J; ++j) {
      dq[j] = qs[j] * st.sd;
      ddq[j] = qss[j] * st.sd * st.sd + qs[j] * st.sdd;
      const double v = lim.vmax[j], a = lim.amax[j];
      rv = std::max(rv, std::abs(dq[j]) / v);
      ra = std::max(ra, std::abs(ddq[j]) / a);
      if (i > 0) {
        rv = std::max(rv, std::abs(q[j] - q[j - J]) / period / v);
        ra = std::max(ra, std::abs(dq[j] - dq[j - J]) / period / a);
      }
      if (lim.jmax) {
        const double jerk = qsss[j] * st.sd * st.sd * st.sd + 3.0 * qss[j] * st.sd * st.sdd +
                            qs[j] * st.sddd;
        rj = std::max(rj, std::abs(jerk) / lim.jmax[j]);
        if (i > 0) rj = std::max(rj, std::abs(ddq[j] - ddq[j - J]) / period / lim.jmax[j]);
      }
    }
  }
  double need = std::max(rv, std::sqrt(ra));
  if (lim.jmax) need = std::max(need, std::cbrt(rj));
  return need;
}

// Scale the law until its clock samples meet the limits, the last sample on a tick.
PlanStatus fit(const ClampedSpline& path, PathLaw& law, double period, double max_samples,
               const Limits& lim, SampledPlan& plan) {
  double scale = std::max(law.scale, 1.0);
  const double base = law.base();
  for (int round = 0; round < kRounds; ++round) {
    const double span = scale * base / period;
    if (!(span < max_samples)) return PlanStatus::kTooLong;
    const double ticks = std::max(1.0, std::ceil(span - 1e-9));
    law.scale = ticks * period / base;
    const double need = sample(path, law, static_cast<std::size_t>(ticks), period, lim, plan);
    if (!std::isfinite(need)) return PlanStatus::kInfeasible;
    if (need <= 1.0) {
      plan.window = law.window;
      plan.scale = law.scale;
      return PlanStatus::kOk;
    }
    // Ticks and scale are tied: a need a hair above 1 still adds a whole tick.
    scale = law.scale * std::max(need * (1.0 + 1e-9), 1.0 + 0.5 / ticks);
  }
  return PlanStatus::kNoScale;
}

// The times [s] the law reaches the knots: interpolated in the samples, refined by Newton.
void passage_times(const ClampedSpline& path, const PathLaw& law, SampledPlan& plan,
                   double period, const std::vector<std::size_t>& knot_index) {
  const std::size_t K = path.count();
  plan.marks.assign(K, 0.0);
  const double duration = law.duration();
  if (law.window == 0.0) {  // the knots are grid nodes: their times are the nodes'
    for (std::size_t k = 0; k < K; ++k) plan.marks[k] = law.scale * law.node_time(knot_index[k]);
  } else {
    std::vector<double> s_t(plan.samples);
    std::size_t ha = 0, hb = 0;
    for (std::size_t i = 0; i < plan.samples; ++i) {
      s_t[i] = law.at(static_cast<double>(i) * period, ha, hb).s;
    }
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

PlanStatus via_plan(const ViaProblem& p, SampledPlan& out) {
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
  PathLaw law(grid, x);
  if (!law.finite()) return PlanStatus::kInfeasible;

  const Limits plain{p.vmax, p.amax, nullptr};
  PathLaw best = law;
  PlanStatus status = fit(path, best, p.period, p.max_samples, plain, out);
  if (status == PlanStatus::kOk && p.jmax) {
    double unit = 0.0;  // the time the jerk limit needs to build up the peak acceleration
    for (std::size_t j = 0; j < J; ++j) {
      double peak = 0.0;
      for (std::size_t i = 0; i < out.samples; ++i) peak = std::max(peak, std::abs(out.ddq[i * J + j]));
      unit = std::max(unit, peak / p.jmax[j]);
    }
    const Limits jerk{p.vmax, p.amax, p.jmax};
    best = law;
    status = fit(path, best, p.period, p.max_samples, jerk, out);
    SampledPlan trial_plan;
    for (double factor : kWindows) {
      PathLaw trial = law;
      trial.window = std::max(factor * unit, p.period);
      const PlanStatus s = fit(path, trial, p.period, p.max_samples, jerk, trial_plan);
      if (s == PlanStatus::kOk && (status != PlanStatus::kOk || trial.duration() < best.duration())) {
        best = trial;
        std::swap(out, trial_plan);
        status = PlanStatus::kOk;
      }
    }
  }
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

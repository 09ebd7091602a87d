#include "motion/path_law.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace cukekin {

PathLaw::PathLaw(const std::vector<double>& s, const std::vector<double>& x) : s_(s) {
  const std::size_t N = s.size();
  sd_.resize(N);
  for (std::size_t i = 0; i < N; ++i) sd_[i] = std::sqrt(std::max(x[i], 0.0));
  u_.resize(N - 1);
  t_nodes_.assign(N, 0.0);
  area_.assign(N, 0.0);  // the integral of s(t) dt up to each node
  for (std::size_t i = 0; i + 1 < N; ++i) {
    const double ds = s[i + 1] - s[i];
    const double dt = 2.0 * ds / (sd_[i] + sd_[i + 1]);  // inf where both rates vanish
    u_[i] = (x[i + 1] - x[i]) / (2.0 * ds);
    t_nodes_[i + 1] = t_nodes_[i] + dt;
    area_[i + 1] = area_[i] + s[i] * dt + sd_[i] * dt * dt / 2.0 + u_[i] * dt * dt * dt / 6.0;
  }
}

bool PathLaw::finite() const { return std::isfinite(t_nodes_.back()); }

std::size_t PathLaw::node(double t, std::size_t hint) const {
  const std::size_t last = s_.size() - 2;
  std::size_t k = std::min(hint, last);
  for (int step = 0; step < 2; ++step, ++k) {  // the next sample is most often here
    if (k > last) break;
    if (t >= t_nodes_[k] && (k == last || t < t_nodes_[k + 1])) return k;
  }
  const auto it = std::upper_bound(t_nodes_.begin(), t_nodes_.end(), t);
  const std::ptrdiff_t i = (it - t_nodes_.begin()) - 1;
  if (i < 0) return 0;
  return std::min(static_cast<std::size_t>(i), last);
}

PathLaw::Raw PathLaw::raw(double t, std::size_t& hint) const {
  const double end = t_nodes_.back();
  const std::size_t k = hint = node(t, hint);
  const double tau = std::clamp(t, 0.0, end) - t_nodes_[k];
  const double s0 = s_[k], v0 = sd_[k], u = u_[k];
  Raw r{};
  if (t <= 0.0) {
    r = {s_.front(), 0.0, 0.0, s_.front() * t};
    r.sdd = t >= 0.0 && t < end ? u : 0.0;
    return r;
  }
  if (t >= end) return {s_.back(), 0.0, 0.0, area_.back() + s_.back() * (t - end)};
  r.s = s0 + v0 * tau + u * tau * tau / 2.0;
  r.sd = std::max(v0 + u * tau, 0.0);
  r.sdd = u;
  r.area = area_[k] + s0 * tau + v0 * tau * tau / 2.0 + u * tau * tau * tau / 6.0;
  return r;
}

PathState PathLaw::at(double t, std::size_t& hint_a, std::size_t& hint_b) const {
  const double tt = t / scale;
  const double k1 = 1.0 / scale, k2 = k1 * k1, k3 = k2 * k1;  // a huge scale: rates 0
  const double w = window;
  if (w == 0.0) {
    const Raw r = raw(tt, hint_a);
    return {r.s, r.sd * k1, r.sdd * k2, 0.0};
  }
  const Raw r1 = raw(tt, hint_a), r0 = raw(tt - w, hint_b);
  double s = std::clamp((r1.area - r0.area) / w, s_.front(), s_.back());
  if (tt >= base()) s = s_.back();
  return {s, (r1.s - r0.s) / w * k1, (r1.sd - r0.sd) / w * k2, (r1.sdd - r0.sdd) / w * k3};
}

namespace {

constexpr double kWindows[] = {0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0};  // x amax / jmax [s]
constexpr int kRounds = 30;
constexpr std::size_t kChunk = std::size_t{1} << 16;  // samples between cancel polls

// The law sampled on ticks 0..n into plan; returns the time scale the samples still need
// (<= 1 when every limit is met at every sample and in every finite difference), or NaN
// when cancelled. jmax null: the jerk is not limited.
double sample(const PathLaw& law, const PathJoints& joints, std::size_t n, const ClockFit& f,
              const double* jmax, SampledPlan& plan, bool& stopped) {
  const std::size_t J = f.joints, count = n + 1, chunk = std::min(count, kChunk);
  const double period = f.period;
  plan.samples = count;
  plan.s.resize(count);
  plan.q.resize(count * J);
  plan.dq.resize(count * J);
  plan.ddq.resize(count * J);
  std::vector<PathState> st(chunk);
  std::vector<double> qs(chunk * J), qss(chunk * J), qsss(f.third ? chunk * J : 0);
  std::size_t hint_a = 0, hint_b = 0;
  double rv = 0.0, ra = 0.0, rj = 0.0;
  for (std::size_t begin = 0; begin < count; begin += chunk) {
    if (cancel_requested(f.cancel)) {
      stopped = true;
      return std::nan("");
    }
    const std::size_t m = std::min(chunk, count - begin);
    for (std::size_t i = 0; i < m; ++i) {
      st[i] = law.at(static_cast<double>(begin + i) * period, hint_a, hint_b);
      plan.s[begin + i] = st[i].s;
    }
    joints(plan.s.data() + begin, m, plan.q.data() + begin * J, qs.data(), qss.data(),
           f.third ? qsss.data() : nullptr);
    for (std::size_t i = 0; i < m; ++i) {
      const std::size_t row = (begin + i) * J;
      const double* q = plan.q.data() + row;
      double* dq = plan.dq.data() + row;
      double* ddq = plan.ddq.data() + row;
      const double sd = st[i].sd, sdd = st[i].sdd, sddd = st[i].sddd;
      for (std::size_t j = 0; j < J; ++j) {
        const double q_s = qs[i * J + j], q_ss = qss[i * J + j];
        dq[j] = q_s * sd;
        ddq[j] = q_ss * sd * sd + q_s * sdd;
        const double v = f.vmax[j], a = f.amax[j];
        rv = std::max(rv, std::abs(dq[j]) / v);
        ra = std::max(ra, std::abs(ddq[j]) / a);
        if (row > 0) {
          rv = std::max(rv, std::abs(q[j] - q[j - J]) / period / v);
          ra = std::max(ra, std::abs(dq[j] - dq[j - J]) / period / a);
        }
        if (jmax) {
          if (f.third) {
            const double jerk = qsss[i * J + j] * sd * sd * sd + 3.0 * q_ss * sd * sdd + q_s * sddd;
            rj = std::max(rj, std::abs(jerk) / jmax[j]);
          }
          if (row > 0) rj = std::max(rj, std::abs(ddq[j] - ddq[j - J]) / period / jmax[j]);
        }
      }
    }
  }
  double need = std::max(rv, std::sqrt(ra));
  if (jmax) need = std::max(need, std::cbrt(rj));
  return need;
}

// Scale the law until its clock samples meet the limits, the last sample on a tick.
PlanStatus fit(PathLaw& law, const PathJoints& joints, const ClockFit& f, const double* jmax,
               SampledPlan& plan) {
  double scale = std::max(law.scale, 1.0);
  const double base = law.base();
  for (int round = 0; round < kRounds; ++round) {
    const double span = scale * base / f.period;
    if (!(span < f.max_samples)) return PlanStatus::kTooLong;
    const double ticks = std::max(1.0, std::ceil(span - 1e-9));
    law.scale = ticks * f.period / base;
    bool stopped = false;
    const double need =
        sample(law, joints, static_cast<std::size_t>(ticks), f, jmax, plan, stopped);
    if (stopped) return PlanStatus::kStopped;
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

}  // namespace

PlanStatus fit_fastest(const PathLaw& law, const PathJoints& joints, const ClockFit& f,
                       PathLaw& best, SampledPlan& out) {
  const std::size_t J = f.joints;
  best = law;
  PlanStatus status = fit(best, joints, f, nullptr, out);
  if (status != PlanStatus::kOk || f.jmax == nullptr) return status;
  double unit = 0.0;  // the time the jerk limit needs to build up the peak acceleration
  for (std::size_t j = 0; j < J; ++j) {
    double peak = 0.0;
    for (std::size_t i = 0; i < out.samples; ++i) peak = std::max(peak, std::abs(out.ddq[i * J + j]));
    unit = std::max(unit, peak / f.jmax[j]);
  }
  best = law;
  status = fit(best, joints, f, f.jmax, out);
  if (status == PlanStatus::kStopped) return status;
  SampledPlan trial_plan;
  for (double factor : kWindows) {
    PathLaw trial = law;
    trial.window = std::max(factor * unit, f.period);
    const PlanStatus s = fit(trial, joints, f, f.jmax, trial_plan);
    if (s == PlanStatus::kStopped) return s;
    if (s == PlanStatus::kOk && (status != PlanStatus::kOk || trial.duration() < best.duration())) {
      best = trial;
      std::swap(out, trial_plan);
      status = PlanStatus::kOk;
    }
  }
  return status;
}

}  // namespace cukekin

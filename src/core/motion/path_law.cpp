#include "motion/path_law.hpp"

#include <algorithm>
#include <cmath>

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

}  // namespace cukekin

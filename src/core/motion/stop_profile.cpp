#include "motion/stop_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <type_traits>

namespace cukekin {
namespace {

constexpr int kScan = 33;  // peak velocities (or braking accelerations) tried before bisecting
constexpr int kBisections = 200;

// A candidate profile: at most 7 segments (a velocity change, a cruise, a stop), kept on
// the stack (the search evaluates about a thousand of them per joint).
struct Plan {
  Segment seg[8];
  std::size_t n = 0;
  void push_back(const Segment& s) { seg[n++] = s; }
  const Segment* begin() const { return seg; }
  const Segment* end() const { return seg + n; }
  Segment* begin() { return seg; }
  Segment* end() { return seg + n; }
};

struct State {
  double p, v, a;
};

State advance(State x, const Plan& plan) {
  for (const Segment& seg : plan) {
    const double t = seg.duration, a = seg.a_start, j = seg.jerk;
    x.p += x.v * t + a * t * t / 2.0 + j * t * t * t / 6.0;
    x.v += a * t + j * t * t / 2.0;
    x.a = a + j * t;
  }
  return x;
}

// The fastest change from (v, a) to (target, 0) with |a| <= amax, |jerk| <= jmax.
void velocity_change(double v, double a, double target, double amax, double jmax, Plan& out) {
  const bool infinite = std::isinf(jmax);
  const double v_stop = infinite ? v : v + a * std::abs(a) / (2.0 * jmax);
  const double sign = target >= v_stop ? 1.0 : -1.0;
  const double a1 = sign * a, dv = sign * (target - v);  // mirrored: the acceleration rises first
  if (infinite) {
    if (dv > 0.0) out.push_back({dv / amax, sign * amax, 0.0});
    return;
  }
  double peak = std::sqrt(std::max(jmax * dv + 0.5 * a1 * a1, 0.0));
  double hold = 0.0;
  if (peak > amax) {
    peak = amax;
    hold = std::max((dv - (2.0 * amax * amax - a1 * a1) / (2.0 * jmax)) / amax, 0.0);
  }
  out.push_back({std::max((peak - a1) / jmax, 0.0), sign * a1, sign * jmax});
  out.push_back({hold, sign * peak, 0.0});
  out.push_back({peak / jmax, sign * peak, -sign * jmax});
}

Plan plan_through(double v0, double a0, double vp, double amax, double jmax, double cruise) {
  Plan plan;
  velocity_change(v0, a0, vp, amax, jmax, plan);
  if (cruise > 0.0) plan.push_back({cruise, 0.0, 0.0});
  velocity_change(vp, 0.0, 0.0, amax, jmax, plan);
  return plan;
}

// A stop whose acceleration never reaches 0 before the end (v0 > 0, a0 < 0: v falls all the
// way): a rise from a0 to a_up <= 0, a fall to a_down (held at -amax if it gets there), a
// rise to 0 as v reaches 0.
std::optional<Plan> braking(double v0, double a0, double a_up, double amax, double jmax) {
  const double down_sq = jmax * v0 + a_up * a_up - 0.5 * a0 * a0;
  if (down_sq < a_up * a_up) return std::nullopt;
  double a_down = -std::sqrt(down_sq), hold = 0.0;
  if (a_down < -amax) {
    a_down = -amax;
    hold = (v0 + (2.0 * a_up * a_up - a0 * a0 - 2.0 * amax * amax) / (2.0 * jmax)) / amax;
    if (hold < 0.0) return std::nullopt;
  }
  Plan plan;
  plan.push_back({(a_up - a0) / jmax, a0, jmax});
  plan.push_back({(a_up - a_down) / jmax, a_up, -jmax});
  plan.push_back({hold, -amax, 0.0});
  plan.push_back({-a_down / jmax, a_down, jmax});
  return plan;
}

// Every root of f on [lo, hi] found by a scan of kScan points and bisection, handed to take
// in increasing order (a take that returns true ends the search); f returns NaN where it is
// undefined (no bracket there).
template <class F, class Take>
void roots(const std::vector<double>& grid, F f, Take take) {
  const auto taken = [&take](double x) {
    if constexpr (std::is_same_v<decltype(take(x)), bool>) {
      return take(x);
    } else {
      take(x);
      return false;
    }
  };
  std::vector<double> values(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) values[k] = f(grid[k]);
  for (std::size_t k = 0; k + 1 < grid.size(); ++k) {
    double lo = grid[k], hi = grid[k + 1];
    const double f_lo = values[k], f_hi = values[k + 1];
    if (std::isnan(f_lo) || std::isnan(f_hi)) continue;
    if (f_lo == 0.0) {
      if (taken(lo)) return;
      continue;
    }
    if ((f_lo < 0.0) == (f_hi < 0.0)) continue;
    for (int i = 0; i < kBisections; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (!(lo < mid && mid < hi)) break;
      const double f_mid = f(mid);
      if (std::isnan(f_mid)) break;
      if ((f_mid < 0.0) == (f_lo < 0.0)) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    if (taken(0.5 * (lo + hi))) return;
  }
}

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> out(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = a + (b - a) * i / (n - 1);
  return out;
}

void braking_candidates(double v0, double a0, double distance, double amax, double jmax,
                        std::vector<Plan>& out) {
  for (double sign : {1.0, -1.0}) {
    const double v = sign * v0, a = sign * a0, d = sign * distance;
    if (!(a < 0.0 && v > 0.0)) continue;
    auto miss = [&](double a_up) {
      const auto plan = braking(v, a, a_up, amax, jmax);
      return plan ? advance({0.0, v, a}, *plan).p - d : std::numeric_limits<double>::quiet_NaN();
    };
    roots(linspace(a, 0.0, kScan), miss, [&](double a_up) {
      if (auto plan = braking(v, a, a_up, amax, jmax)) {
        for (Segment& seg : *plan) {
          seg.a_start *= sign;
          seg.jerk *= sign;
        }
        out.push_back(*plan);
      }
    });
  }
}

bool lands(double v0, double a0, double distance, const Plan& plan) {
  double total = 0.0;
  for (const Segment& seg : plan) {
    if (!(std::isfinite(seg.duration) && seg.duration >= 0.0)) return false;
    total += seg.duration;
  }
  const State end = advance({0.0, v0, a0}, plan);
  const double scale = std::abs(distance) + std::abs(v0) * total + 1e-300;
  return std::abs(end.p - distance) <= 1e-6 * scale && std::abs(end.v) <= 1e-6 * (std::abs(v0) + 1.0);
}

}  // namespace

namespace {
template <class Segments>
double total_time(const Segments& segments) {
  double total = 0.0;
  for (const Segment& seg : segments) total += seg.duration;
  return total;
}
}  // namespace

double profile_duration(const std::vector<Segment>& segments) { return total_time(segments); }

std::vector<Segment> stop_profile(double v0, double a0, double distance, double vmax,
                                  double amax, double jmax) {
  auto reach = [&](double vp) {
    return advance({0.0, v0, a0}, plan_through(v0, a0, vp, amax, jmax, 0.0)).p - distance;
  };
  std::vector<Plan> candidates;
  const double high = reach(vmax), low = reach(-vmax);
  if (high <= 0.0) candidates.push_back(plan_through(v0, a0, vmax, amax, jmax, -high / vmax));
  if (low >= 0.0) candidates.push_back(plan_through(v0, a0, -vmax, amax, jmax, low / vmax));
  const double v_stop = std::isinf(jmax) ? v0 : v0 + a0 * std::abs(a0) / (2.0 * jmax);
  std::vector<double> grid = linspace(-vmax, vmax, kScan);
  grid.push_back(std::clamp(v_stop, -vmax, vmax));
  std::sort(grid.begin(), grid.end());
  grid.erase(std::unique(grid.begin(), grid.end()), grid.end());
  roots(grid, reach, [&](double vp) { candidates.push_back(plan_through(v0, a0, vp, amax, jmax, 0.0)); });
  if (!std::isinf(jmax)) braking_candidates(v0, a0, distance, amax, jmax, candidates);
  if (candidates.empty()) candidates.push_back(plan_through(v0, a0, 0.0, amax, jmax, 0.0));
  const Plan* best = nullptr;
  for (const Plan& c : candidates) {
    if (!lands(v0, a0, distance, c)) continue;
    if (!best || total_time(c) < total_time(*best)) best = &c;
  }
  if (!best) {  // none lands within the tolerance: the fastest candidate
    for (const Plan& c : candidates) {
      if (!best || total_time(c) < total_time(*best)) best = &c;
    }
  }
  std::vector<Segment> out;
  for (const Segment& seg : *best) {
    if (seg.duration > 0.0) out.push_back(seg);
  }
  return out;
}

std::vector<Segment> timed_profile(double v0, double a0, double distance, double vmax,
                                   double amax, double jmax, double duration,
                                   const std::vector<Segment>& fastest) {
  const double tolerance = 1e-9 * std::max(duration, 1.0);
  if (total_time(fastest) >= duration - tolerance) return fastest;
  // The same three phases with a cruise at a lower peak velocity: the cruise covers what the
  // velocity change and the stop leave, and the duration grows without bound as vp nears 0.
  auto cruise = [&](double vp) {
    if (vp == 0.0) return std::numeric_limits<double>::quiet_NaN();
    const double c = (distance - advance({0.0, v0, a0}, plan_through(v0, a0, vp, amax, jmax, 0.0)).p) / vp;
    return c >= 0.0 ? c : std::numeric_limits<double>::quiet_NaN();
  };
  auto late = [&](double vp) {  // cruise(vp)'s plan, timed (one plan_through per point)
    if (vp == 0.0) return std::numeric_limits<double>::quiet_NaN();
    const Plan plan = plan_through(v0, a0, vp, amax, jmax, 0.0);
    const double c = (distance - advance({0.0, v0, a0}, plan).p) / vp;
    return c >= 0.0 ? total_time(plan) + c - duration : std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<double> grid = linspace(-vmax, vmax, 2 * kScan);
  std::optional<Plan> found;
  roots(grid, late, [&](double vp) {  // the first that lands on time ends the search
    const double c = cruise(vp);
    if (std::isnan(c)) return false;
    Plan plan = plan_through(v0, a0, vp, amax, jmax, c);
    if (lands(v0, a0, distance, plan) && std::abs(total_time(plan) - duration) <= 1e-6 * duration) {
      found = plan;
    }
    return found.has_value();
  });
  if (!found) return fastest;  // none in this family: the fastest, then at rest on the goal
  std::vector<Segment> out;
  for (const Segment& seg : *found) {
    if (seg.duration > 0.0) out.push_back(seg);
  }
  return out;
}

void sample_profile(double p0, double v0, double a0, const std::vector<Segment>& segments,
                    double goal, double period, std::size_t n, std::size_t stride, double* p,
                    double* v, double* a) {
  const double duration = profile_duration(segments);
  std::size_t k = 0;
  double start_time = 0.0;
  State start{p0, v0, a0};
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * period;
    double* pi = p + i * stride;
    double* vi = v + i * stride;
    double* ai = a + i * stride;
    if (t >= duration) {
      *pi = goal;
      *vi = *ai = 0.0;
      continue;
    }
    while (k + 1 < segments.size() && t >= start_time + segments[k].duration) {
      Plan one;
      one.push_back(segments[k]);
      start = advance(start, one);
      start_time += segments[k].duration;
      ++k;
    }
    const Segment& seg = segments[k];
    const double tau = t - start_time;
    *pi = start.p + start.v * tau + seg.a_start * tau * tau / 2.0 + seg.jerk * tau * tau * tau / 6.0;
    *vi = start.v + seg.a_start * tau + seg.jerk * tau * tau / 2.0;
    *ai = seg.a_start + seg.jerk * tau;
  }
}

}  // namespace cukekin

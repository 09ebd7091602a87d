#include "motion/topp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace cukekin {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// u >= lo_c + lo_d x (lower lines) and u <= hi_c + hi_d x (upper lines) at one grid point,
// plus 0 <= x <= x_cap from the constraints that do not involve u.
struct Stage {
  std::vector<double> lo_c, lo_d, hi_c, hi_d;
  double x_cap = kInf;

  void clear() {
    lo_c.clear();
    lo_d.clear();
    hi_c.clear();
    hi_d.clear();
    x_cap = kInf;
  }
};

// -A <= a u + b x <= A as bounds on u (lines in x), or on x alone when a vanishes.
void add_joint(double a, double b, double A, Stage& st) {
  // A joint that hardly moves along the path here (|a| tiny next to |b|) bounds x through b
  // alone: the u-lines would be ill-conditioned and matter only for unbounded u.
  if (std::abs(a) <= 1e-12 * std::abs(b) || a == 0.0) {
    if (b != 0.0) st.x_cap = std::min(st.x_cap, A / std::abs(b));
    return;
  }
  const double c1 = A / a, c2 = -A / a, d = -b / a;
  st.hi_c.push_back(a > 0.0 ? c1 : c2);
  st.hi_d.push_back(d);
  st.lo_c.push_back(a > 0.0 ? c2 : c1);
  st.lo_d.push_back(d);
}

// The constraints of grid point i on (u_i, x_i). With a next point (ds = s_{i+1} - s_i),
// the accelerations there are bounded too, with the same u and x_{i+1} = x_i + 2 ds u_i
// (TOPP-RA's first-order interpolation): the constant u of an interval keeps both ends
// within the limits, which matters where q_s is small and u large (a path's clamped ends).
void build_stage(const ToppProblem& p, std::size_t i, Stage& st, double ds) {
  st.clear();
  const std::size_t J = p.joints;
  for (std::size_t j = 0; j < J; ++j) {
    const double a = p.q_s[i * J + j], b = p.q_ss[i * J + j];
    const double v = p.vmax[j], A = p.amax[j];
    if (a != 0.0) st.x_cap = std::min(st.x_cap, (v / a) * (v / a));
    add_joint(a, b, A, st);
    if (ds > 0.0) {
      const double a1 = p.q_s[(i + 1) * J + j], b1 = p.q_ss[(i + 1) * J + j];
      add_joint(a1 + 2.0 * ds * b1, b1, A, st);
    }
  }
}

// The interval of x in [0, x_cap] for which max(lower lines) <= min(upper lines).
bool feasible_x(const Stage& st, double& x_lo, double& x_hi) {
  x_lo = 0.0;
  x_hi = st.x_cap;
  for (std::size_t k = 0; k < st.lo_c.size(); ++k) {
    for (std::size_t m = 0; m < st.hi_c.size(); ++m) {
      // lo_k(x) <= hi_m(x)  <=>  A + B x <= 0
      const double A = st.lo_c[k] - st.hi_c[m], B = st.lo_d[k] - st.hi_d[m];
      const double scale = std::abs(st.lo_c[k]) + std::abs(st.hi_c[m]);
      const double slope_scale = std::abs(st.lo_d[k]) + std::abs(st.hi_d[m]);
      if (std::abs(B) <= 1e-14 * slope_scale) {
        if (A > 1e-12 * scale) return false;
        continue;
      }
      const double root = -A / B;
      if (B > 0.0) {
        x_hi = std::min(x_hi, root);
      } else {
        x_lo = std::max(x_lo, root);
      }
    }
  }
  const double slack = 1e-12 * std::max(1.0, std::abs(x_hi));
  if (x_lo > x_hi + slack) return false;
  if (x_lo > x_hi) x_lo = x_hi;
  return true;
}

double upper_u(const Stage& st, double x) {
  double u = kInf;
  for (std::size_t m = 0; m < st.hi_c.size(); ++m) u = std::min(u, st.hi_c[m] + st.hi_d[m] * x);
  return u;
}

double lower_u(const Stage& st, double x) {
  double u = -kInf;
  for (std::size_t k = 0; k < st.lo_c.size(); ++k) u = std::max(u, st.lo_c[k] + st.lo_d[k] * x);
  return u;
}

void add_reach(Stage& st, double ds, double next_lo, double next_hi) {
  // next_lo <= x + 2 ds u <= next_hi
  const double w = 1.0 / (2.0 * ds);
  st.lo_c.push_back(next_lo * w);
  st.lo_d.push_back(-w);
  st.hi_c.push_back(next_hi * w);
  st.hi_d.push_back(-w);
}

}  // namespace

ToppStatus topp_reachability(const ToppProblem& p, double* x) {
  const std::size_t N = p.points;
  if (N < 2) return ToppStatus::kInfeasible;
  std::vector<double> lo(N), hi(N);
  Stage st;
  // The last point: x = x_end, if the limits there allow it.
  build_stage(p, N - 1, st, 0.0);
  {
    double a, b;
    if (!feasible_x(st, a, b)) return ToppStatus::kInfeasible;
    const double slack = 1e-9 * std::max(1.0, p.x_end);
    if (p.x_end < a - slack || p.x_end > b + slack) return ToppStatus::kInfeasible;
    lo[N - 1] = hi[N - 1] = p.x_end;
  }
  for (std::size_t n = N - 1; n-- > 0;) {
    build_stage(p, n, st, p.s[n + 1] - p.s[n]);
    add_reach(st, p.s[n + 1] - p.s[n], lo[n + 1], hi[n + 1]);
    if (!feasible_x(st, lo[n], hi[n])) return ToppStatus::kInfeasible;
  }
  const double slack0 = 1e-9 * std::max(1.0, hi[0]);
  if (p.x_start < lo[0] - slack0 || p.x_start > hi[0] + slack0) {
    return ToppStatus::kStartUncontrollable;
  }
  x[0] = std::clamp(p.x_start, lo[0], hi[0]);
  for (std::size_t n = 0; n + 1 < N; ++n) {
    const double ds = p.s[n + 1] - p.s[n];
    build_stage(p, n, st, ds);
    add_reach(st, ds, lo[n + 1], hi[n + 1]);
    double u = upper_u(st, x[n]);
    u = std::max(u, lower_u(st, x[n]));  // only rounding can put the lower above the upper
    x[n + 1] = std::clamp(x[n] + 2.0 * ds * u, lo[n + 1], hi[n + 1]);
    if (x[n + 1] < 0.0) x[n + 1] = 0.0;
  }
  return ToppStatus::kOk;
}

}  // namespace cukekin

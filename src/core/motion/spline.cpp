#include "motion/spline.hpp"

#include <algorithm>
#include <cmath>

namespace cukekin {

ClampedSpline::ClampedSpline(const double* knots, std::size_t count, std::size_t joints)
    : count_(count), joints_(joints), linear_(count == 2), knots_(knots) {
  const std::size_t K = count, J = joints;
  s_.assign(K, 0.0);
  h_.assign(K - 1, 0.0);
  m_.assign(K * J, 0.0);
  for (std::size_t k = 0; k + 1 < K; ++k) {
    double sum = 0.0;
    for (std::size_t j = 0; j < J; ++j) {
      const double d = knots[(k + 1) * J + j] - knots[k * J + j];
      sum += d * d;
    }
    h_[k] = std::sqrt(sum);
    s_[k + 1] = s_[k] + h_[k];
  }
  if (linear_) return;
  // Rows: 2 h0 m0 + h0 m1 = 6 d0; h_{i-1} m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_i m_{i+1}
  // = 6 (d_i - d_{i-1}); h_{K-2} m_{K-2} + 2 h_{K-2} m_{K-1} = -6 d_{K-2} (d: the slopes).
  // Forward elimination keeps the modified upper diagonal (shared by every joint).
  std::vector<double> upper(K, 0.0), rhs(K * J, 0.0);
  auto slope = [&](std::size_t k, std::size_t j) {
    return (knots[(k + 1) * J + j] - knots[k * J + j]) / h_[k];
  };
  for (std::size_t i = 0; i < K; ++i) {
    const double sub = i == 0 ? 0.0 : h_[i - 1];
    const double diag = i == 0 ? 2.0 * h_[0] : i + 1 == K ? 2.0 * h_[K - 2] : 2.0 * (h_[i - 1] + h_[i]);
    const double sup = i + 1 == K ? 0.0 : h_[i];
    const double pivot = diag - (i == 0 ? 0.0 : sub * upper[i - 1]);
    upper[i] = sup / pivot;
    for (std::size_t j = 0; j < J; ++j) {
      const double r = i == 0       ? 6.0 * slope(0, j)
                       : i + 1 == K ? -6.0 * slope(K - 2, j)
                                    : 6.0 * (slope(i, j) - slope(i - 1, j));
      const double before = i == 0 ? 0.0 : sub * rhs[(i - 1) * J + j];
      rhs[i * J + j] = (r - before) / pivot;
    }
  }
  for (std::size_t j = 0; j < J; ++j) m_[(K - 1) * J + j] = rhs[(K - 1) * J + j];
  for (std::size_t i = K - 1; i-- > 0;) {
    for (std::size_t j = 0; j < J; ++j) {
      m_[i * J + j] = rhs[i * J + j] - upper[i] * m_[(i + 1) * J + j];
    }
  }
}

bool ClampedSpline::finite() const {
  if (!std::isfinite(s_.back())) return false;
  return std::all_of(m_.begin(), m_.end(), [](double v) { return std::isfinite(v); });
}

std::size_t ClampedSpline::segment(double s, std::size_t hint) const {
  const std::size_t last = count_ - 2;
  std::size_t k = std::min(hint, last);
  if (s >= s_[k] && (k == last || s < s_[k + 1])) return k;
  if (k < last && s >= s_[k + 1] && (k + 1 == last || s < s_[k + 2])) return k + 1;
  const auto it = std::upper_bound(s_.begin(), s_.end(), s);
  const std::ptrdiff_t i = (it - s_.begin()) - 1;
  if (i < 0) return 0;
  return std::min(static_cast<std::size_t>(i), last);
}

void ClampedSpline::evaluate(double s, std::size_t k, double* q, double* q_s, double* q_ss,
                             double* q_sss) const {
  const std::size_t J = joints_;
  const double h = h_[k];
  const double b = (s - s_[k]) / h, a = 1.0 - b;
  const double* y0 = knots_ + k * J;
  const double* y1 = knots_ + (k + 1) * J;
  const double* m0 = m_.data() + k * J;
  const double* m1 = m_.data() + (k + 1) * J;
  for (std::size_t j = 0; j < J; ++j) {
    if (q) q[j] = a * y0[j] + b * y1[j] + ((a * a * a - a) * m0[j] + (b * b * b - b) * m1[j]) * h * h / 6.0;
    if (q_s) {
      q_s[j] = (y1[j] - y0[j]) / h - (3.0 * a * a - 1.0) / 6.0 * h * m0[j] +
               (3.0 * b * b - 1.0) / 6.0 * h * m1[j];
    }
    if (q_ss) q_ss[j] = a * m0[j] + b * m1[j];
    if (q_sss) q_sss[j] = (m1[j] - m0[j]) / h;
  }
}

std::vector<double> ClampedSpline::grid(std::size_t points,
                                        std::vector<std::size_t>& knot_index) const {
  std::vector<double> out;
  knot_index.assign(count_, 0);
  const double length = s_.back();
  for (std::size_t k = 0; k + 1 < count_; ++k) {
    const double share = std::ceil(static_cast<double>(points) * h_[k] / length);
    const std::size_t n = std::max<std::size_t>(4, static_cast<std::size_t>(share));
    knot_index[k] = out.size();
    for (std::size_t i = 0; i < n; ++i) {
      out.push_back(s_[k] + (s_[k + 1] - s_[k]) * static_cast<double>(i) / static_cast<double>(n));
    }
  }
  knot_index[count_ - 1] = out.size();
  out.push_back(s_.back());
  return out;
}

}  // namespace cukekin

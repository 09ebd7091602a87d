// The clamped cubic spline through joint waypoints, parameterised by chord length (the
// compiled twin of cukekin/motion/_spline.py, the path TOPP-RA's examples time).
//
// q(s) passes knot k at s_k (the cumulative Euclidean length of the joint steps), is C2 and
// has dq/ds = 0 at both ends. Its second derivatives at the knots solve a tridiagonal,
// diagonally dominant system (the Thomas algorithm: O(K J)). Through two knots it is the
// straight line between them, parameterised uniformly.
#pragma once

#include <cstddef>
#include <vector>

namespace cukekin {

class ClampedSpline {
 public:
  // knots: (K, J) row-major, K >= 2, consecutive rows distinct.
  ClampedSpline(const double* knots, std::size_t count, std::size_t joints);

  std::size_t joints() const { return joints_; }
  std::size_t count() const { return count_; }
  const std::vector<double>& s() const { return s_; }
  double length() const { return s_.back(); }
  // Whether the chord lengths and the second derivatives are finite.
  bool finite() const;

  // The segment holding s (numpy's clip(searchsorted(s_, s, "right") - 1, 0, K - 2)),
  // starting the search from hint (samples in increasing order cost O(1) each).
  std::size_t segment(double s, std::size_t hint) const;

  // q, dq/ds, d2q/ds2, d3q/ds3 (each J values; any may be null) at s in segment k.
  void evaluate(double s, std::size_t k, double* q, double* q_s, double* q_ss,
                double* q_sss) const;

  // About `points` parameters, spaced evenly per segment (>= 4 a segment), the knots
  // among them; knot_index (K) receives each knot's position in the grid.
  std::vector<double> grid(std::size_t points, std::vector<std::size_t>& knot_index) const;

 private:
  std::size_t count_, joints_;
  bool linear_;
  const double* knots_;
  std::vector<double> s_, h_, m_;
};

}  // namespace cukekin

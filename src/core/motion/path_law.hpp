// The time law s(t) of a TOPP solution (the compiled twin of cukekin/motion/_topp.py's
// PathLaw): piecewise quadratic between the grid nodes (d2s/dt2 constant on an interval),
// optionally averaged over a moving window of width w (a box filter: d2s/dt2 continuous,
// d3s/dt3 bounded, the motion w longer), and run `scale` times slower.
#pragma once

#include <cstddef>
#include <vector>

namespace cukekin {

// s and its first three time derivatives at one time.
struct PathState {
  double s, sd, sdd, sddd;
};

class PathLaw {
 public:
  // s: the grid (N >= 2, increasing); x = (ds/dt)^2 there (>= 0).
  PathLaw(const std::vector<double>& s, const std::vector<double>& x);

  // Whether the end is reached in finite time.
  bool finite() const;
  // The TOPP time plus the window, before scaling [s].
  double base() const { return t_nodes_.back() + window; }
  double duration() const { return scale * base(); }
  // The time the unsmoothed, unscaled law reaches node i [s].
  double node_time(std::size_t i) const { return t_nodes_[i]; }

  // (s, ds/dt, d2s/dt2, d3s/dt3) at time t [s]; hints carry the node search between calls.
  PathState at(double t, std::size_t& hint_a, std::size_t& hint_b) const;

  double window = 0.0;  // [s]
  double scale = 1.0;   // >= 1

 private:
  struct Raw {
    double s, sd, sdd, area;
  };
  Raw raw(double t, std::size_t& hint) const;
  std::size_t node(double t, std::size_t hint) const;

  std::vector<double> s_, sd_, u_, t_nodes_, area_;
};

}  // namespace cukekin

// Shortening a free path: random shortcuts, then a greedy pass (plan/shortcut.cpp).
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "plan/motion.hpp"
#include "plan/rng.hpp"

namespace cukekin::plan {

// How one segment of a path was proven free: as one motion (`whole`: the straight line, a
// shortcut) or as the first pieces of a tree's growth `from -> to` (n each) that cover its
// fractions [0, upto] (the segment runs from `from` to the node at `upto`, on that line).
struct Proof {
  bool whole = false;
  std::vector<double> from, to;
  double upto = 1;
};

// Pairs (i, j) of waypoints whose straight motion was refused.
using Pairs = std::vector<std::pair<std::size_t, std::size_t>>;

// `path`: K x n waypoints whose segments are proven free (`proofs`, K - 1 of them, kept in
// step with the path). Each waypoint is joined to the farthest later one it reaches (the
// greedy pass), then `attempts` random pairs (i, j) of what is left are joined when the
// straight motion between them is proven free, then, if they joined any, the greedy pass
// once more. A pair refused is not tried again until the path changes; `line_refused`: the
// motion between the path's ends is known refused (the planner's straight line), never
// tried. `greedy_done`: the path is already the greedy pass's (the lazy search's proof,
// rrt_connect.cpp), the pairs it refused in `*greedy_done`: the random attempts only, then
// the greedy pass if they joined any. Stops at the Motion's deadline, the path as it is
// then (still free).
void shortcut(std::vector<double>& path, std::size_t n, Motion& motion, Rng& rng,
              std::size_t attempts, std::vector<Proof>& proofs, bool line_refused,
              const Pairs* greedy_done = nullptr);

// Proves once more the segments of `path` (K x n) that were not proven as one motion: each
// by the very pieces of its growth that proved it, at the planner's own refinement
// (Motion::replay), so that a tight segment the planner proved is never reported as a
// defect. True when all are proven before the deadline; `blocked` set when one is not
// (never expected).
bool verify(const std::vector<double>& path, std::size_t n, Motion& motion,
            const std::vector<Proof>& proofs, bool& blocked);

}  // namespace cukekin::plan

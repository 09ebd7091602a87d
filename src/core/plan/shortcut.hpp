// Shortening a free path: random shortcuts, then a greedy pass (plan/shortcut.cpp).
#pragma once

#include <cstddef>
#include <vector>

#include "plan/motion.hpp"
#include "plan/rng.hpp"

namespace cukekin::plan {

// `path`: K x n waypoints whose segments are proven free. `attempts` random pairs (i, j)
// are joined when the straight motion between them is proven free, then each waypoint is
// joined to the farthest later one it reaches. Stops at the Motion's deadline, the path
// as it is then (still free). `whole` (K - 1 on return): whether each segment was proven
// free as one motion (the others are unions of proven steps of the trees).
void shortcut(std::vector<double>& path, std::size_t n, Motion& motion, Rng& rng,
              std::size_t attempts, std::vector<bool>& whole);

// Proves the segments of `path` (K x n) that `whole` does not say were proven as one
// motion; one that is not (the steps of a tree's growth, proven one by one) is split at its
// middle, down to 1/1024 of it. True when all are proven before the deadline; `blocked`
// set when one is not (never expected: each is a union of proven steps).
bool verify(std::vector<double>& path, std::size_t n, Motion& motion,
            const std::vector<bool>& whole, bool& blocked);

}  // namespace cukekin::plan

// RRT-Connect and shortcutting on a collision Checker, in one call (plan/rrt_connect.cpp).
//
// Free of Pinocchio, coal and Python. Every motion the planner accepts is proven free on
// the checker's exact geometry by the sweep test of plan/motion.hpp; the deadline bounds
// every phase (the straight line, the trees, the shortcuts and the final verification) and
// the Cancel (Ctrl-C) is asked at every check.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "collision/checker.hpp"
#include "common/cancel.hpp"

namespace cukekin::plan {

// The arm and what a motion check needs of it; every pointer is the caller's and outlives
// the call. Configurations are the arm's n == checker->nq() coordinates (the checker expands
// mimic joints itself).
struct Problem {
  const col::Checker* checker = nullptr;
  std::size_t n = 0;
  // (arm_count + pair_count) x n: row j bounds how far pair j's shapes approach per unit of
  // each joint (an arm shape against the scene, then the self pairs), as _bound.py gives.
  const double* weights = nullptr;
  double margin = 0;  // [m]
  bool self = true;
  const double* lower = nullptr;  // n, finite: the sampling box (the limits, +-pi where none)
  const double* upper = nullptr;
  const double* start = nullptr;  // n, free and within the box
  const double* goal = nullptr;
};

struct Options {
  std::uint64_t seed = 0;
  double step = 0.05;           // [rad] the largest L2 step between tree nodes
  double extend_steps = 40;     // steps of one extension toward a sample
  std::size_t connect_steps = 4096;  // steps of one connection at most
  std::size_t shortcuts = 50;   // random shortcut attempts
  double search_seconds = 1;    // from the call: the trees stop then
  double seconds = 1;           // from the call: every phase stops then
  std::size_t threads = 1;      // for edges of many pieces (plan/motion.cpp)
  // Lazy trees: a growth checks some of its nodes only, and a path through the trees is
  // proven once it is found, by the greedy pass (the segments it skips are never proven;
  // a tree's segment that fails cuts its tree there, and after a few failures the
  // unproven nodes leave and the search goes on eagerly: rrt_connect.cpp); else every
  // step is proven as it is added.
  bool lazy = true;
};

enum class Status : int {
  solved = 0,
  no_path = 1,        // none found before the search's deadline
  cancelled = 2,
  unverified = 3,     // a path whose final verification failed (never expected)
  start_collides = 4,
  goal_collides = 5,
};

struct Stats {
  double first_solution = -1;  // [s] from the call to the first path (-1: none)
  double seconds = 0;          // [s] the whole call
  double shortcut_seconds = 0;  // [s] in shortcutting (greedy, random; lazy: the greedy
                                // pass proves the first path, its time is here too)
  double verify_seconds = 0;   // [s] in the final verification
  std::size_t iterations = 0;  // vias tried and RRT-Connect iterations (0: the line was free)
  std::size_t checks = 0;      // configurations the checker was asked about
  std::size_t nodes = 0;       // tree nodes, both trees (3: through a via, no tree)
  bool verified = false;       // every segment re-proven before the deadline
};

struct Result {
  Status status = Status::no_path;
  std::vector<double> path;     // K x n waypoints (solved)
  std::vector<double> refused;  // up to 64 configurations (n each) where motions failed
  Stats stats;
};

Result plan(const Problem& problem, const Options& options, Cancel* cancel = nullptr);

}  // namespace cukekin::plan

// RRT-Connect (Kuffner and LaValle 2000) on proven motions, then shortcuts (planner.hpp).
//
// Two trees, from the start and from the goal, take turns: one grows a few steps toward a
// random sample, the other then grows toward the first one's new node until it meets it
// or is stopped. A tree's nodes lie at most `step` apart; the steps of one growth are
// proven in order and the growth stops at the first that is not (motion.hpp), so nothing
// is computed past it. Nodes of one growth lie on one line: the path keeps only the
// corners, each segment the union of proven steps.
//
// Lazy trees (Options::lazy, Bohlin and Kavraki's lazy PRM applied to RRT-Connect): a
// growth checks only every kLazyEvery-th node and its last at the margin, up to the first
// that collides; a path found through the trees is then proven by the greedy pass of
// shortcut.hpp at once: from each corner the farthest later corner a straight motion
// proven free reaches, else the tree's segment to the next corner, proven as one motion
// (reusing what earlier proofs proved of a line). The segments a shortcut skips are never
// proven. A failed proof of a tree's segment cuts its line at the first piece not proven;
// after kLazyFailures of them every node on no proven motion leaves the trees and the
// search goes on eagerly.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include "plan/motion.hpp"
#include "plan/planner.hpp"
#include "plan/rng.hpp"
#include "plan/shortcut.hpp"

namespace cukekin::plan {
namespace {

struct Tree {
  std::size_t n;
  std::vector<double> q;             // nodes x n
  std::vector<std::int64_t> parent;  // -1: the root
  std::vector<std::int64_t> line;    // the growth that added the node (its line; -1: the root)
  std::vector<std::uint32_t> step;   // the node's step on its line (k of the line's steps)
  std::vector<std::size_t> base;     // per line: the node it grew from
  std::vector<std::uint32_t> steps;  // per line: the steps its motion was cut into
  std::vector<double> to;            // per line: the end of its motion (n each)
  // The lazy search's: per node, whether it was cut off (a failed proof on its branch);
  // per line, its first node and the steps from its base proven free as one motion.
  std::vector<std::uint8_t> dead;
  std::vector<std::size_t> first;
  std::vector<std::uint32_t> proven;
  std::vector<std::uint8_t> eager;  // per line: proven as it grew (prefix's pieces)

  Tree(std::size_t n_, const double* root)
      : n(n_), q(root, root + n_), parent{-1}, line{-1}, step{0}, dead{0} {}
  std::size_t size() const { return parent.size(); }
  const double* at(std::size_t k) const { return &q[k * n]; }

  std::size_t nearest(const double* target) const {
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < size(); ++k) {
      if (dead[k]) continue;
      const double* x = at(k);
      double d = 0;
      for (std::size_t i = 0; i < n; ++i) d += (x[i] - target[i]) * (x[i] - target[i]);
      if (d < best_d) {
        best_d = d;
        best = k;
      }
    }
    return best;
  }

  // The nodes from `node` to the root, each a corner (the interior nodes of one growth's
  // line left out): corner k + 1 is the base of corner k's line.
  std::vector<std::size_t> branch(std::size_t node) const {
    std::vector<std::size_t> out{node};
    std::int64_t child_line = line[node];
    for (std::int64_t k = parent[node]; k >= 0; k = parent[static_cast<std::size_t>(k)]) {
      const auto u = static_cast<std::size_t>(k);
      if (parent[u] >= 0 && line[u] == child_line) continue;  // on the child's line
      out.push_back(u);
      child_line = line[u];
    }
    return out;
  }

  // The lazy search's cut: the nodes of `node`'s line from its step `keep + 1` on, and
  // every node below them, leave the tree (a line's nodes are contiguous, and a node's
  // parent comes before it).
  void cut(std::size_t node, std::uint32_t keep) {
    const auto l = static_cast<std::size_t>(line[node]);
    const std::size_t from = first[l] + keep;
    for (std::size_t k = from; k < size(); ++k)
      if (k < first[l] + steps_of(l) || dead[static_cast<std::size_t>(parent[k])]) dead[k] = 1;
  }
  // The nodes on no proven motion from the root leave the tree (the lazy search gives up).
  void drop_unproven() {
    for (std::size_t k = 1; k < size(); ++k) {
      const auto l = static_cast<std::size_t>(line[k]);
      if (step[k] > proven[l] || dead[static_cast<std::size_t>(parent[k])]) dead[k] = 1;
    }
  }
  // The nodes line l holds (those after its first up to the next line's or the end).
  std::size_t steps_of(std::size_t l) const {
    return (l + 1 < first.size() ? first[l + 1] : size()) - first[l];
  }

  // How the segment from corner `node` to its line's base was proven (prefix's pieces).
  Proof proof(std::size_t node) const {
    const auto l = static_cast<std::size_t>(line[node]);
    if (!eager[l]) return Proof{true, {}, {}, 1};  // proven by the lazy search, as one motion
    const double* from = at(base[l]);
    return Proof{false, std::vector<double>(from, from + n),
                 std::vector<double>(to.begin() + static_cast<std::ptrdiff_t>(l * n),
                                     to.begin() + static_cast<std::ptrdiff_t>((l + 1) * n)),
                 static_cast<double>(step[node]) / static_cast<double>(steps[l])};
  }
};

// The trees' coordinates at most (64 MiB): steps of nanoradians and a long timeout would
// otherwise fill the memory with nodes.
constexpr std::size_t kMaxValues = std::size_t{1} << 23;
// The lazy search: every kLazyEvery-th node of a growth checked (and its last); after
// kLazyFailures paths whose proof failed, the nodes on no proven motion leave the trees
// and they are proven as they grow (a narrow passage that the nodes' checks miss would
// otherwise be crossed again and again: measured, 8 and 3 asked the fewest checks on the
// benchmarks' sets with the greedy proof, docs/performance.md).
// The vias tried before the trees (Planner::vias): the first joint moved by 1/6 of its
// sampling range up and down, then by 2/6 (measured on the benchmarks' sets: 4 such vias
// cut the cucumber arm's checks by half or more and left the Panda's and the UR5's median
// as it was or lower, docs/performance.md).
constexpr std::size_t kVias = 4;
constexpr double kViaReach = 1.0 / 6.0;
constexpr std::size_t kLazyEvery = 8;
constexpr std::size_t kLazyFailures = 3;

class Planner {
 public:
  Planner(const Problem& p, const Options& o, Cancel* cancel, Clock::time_point started)
      : p_(p), o_(o), started_(started),
        search_end_(started + to_duration(o.search_seconds)),
        end_(started + to_duration(o.seconds)),
        motion_(p, search_end_, o.threads, cancel), rng_(o.seed) {}

  Result run() {
    Result r;
    const std::size_t n = p_.n;
    if (!motion_.at_margin(p_.start) || !motion_.at_margin(p_.goal)) {
      r.status = motion_.at_margin(p_.start) ? Status::goal_collides : Status::start_collides;
      finish(r);
      return r;
    }
    bool solved = motion_.check(p_.start, p_.goal) == Verdict::free;
    std::vector<double> path;
    if (solved) {
      path.assign(p_.start, p_.start + n);
      path.insert(path.end(), p_.goal, p_.goal + n);
    } else {
      solved = vias(path, r.stats) || search(path, r.stats);
    }
    r.stats.nodes = trees_size_;
    if (!solved) {
      r.status = motion_.cancelled() ? Status::cancelled : Status::no_path;
      finish(r);
      return r;
    }
    r.stats.first_solution = seconds_since(started_);
    motion_.set_deadline(end_);
    // The straight line was proven as one motion; a tree's path as steps of its growths.
    if (r.stats.iterations == 0) proofs_.assign(1, Proof{true, {}, {}, 1});
    if (r.stats.iterations > 0) {
      const auto t0 = Clock::now();
      shortcut(path, n, motion_, rng_, o_.shortcuts, proofs_, true,
               o_.lazy ? &greedy_refused_ : nullptr);
      r.stats.shortcut_seconds = seconds_since(t0) + greedy_seconds_;
    }
    const auto t1 = Clock::now();
    bool blocked = false;
    r.stats.verified = verify(path, n, motion_, proofs_, blocked);
    r.stats.verify_seconds = seconds_since(t1);
    if (motion_.cancelled()) {
      r.status = Status::cancelled;
    } else if (blocked) {
      r.status = Status::unverified;
    } else {
      r.status = Status::solved;
      std::copy(p_.start, p_.start + n, path.begin());  // the ends exactly
      std::copy(p_.goal, p_.goal + n, path.end() - static_cast<std::ptrdiff_t>(n));
      r.path = std::move(path);
    }
    finish(r);
    return r;
  }

 private:
  static Clock::duration to_duration(double seconds) {
    return std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(std::min(seconds, 1e9)));
  }
  static double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  }

  void finish(Result& r) {
    r.stats.checks = motion_.checks();
    r.stats.seconds = seconds_since(started_);
    for (const auto& q : motion_.refused()) r.refused.insert(r.refused.end(), q.begin(), q.end());
  }

  // Grows `tree` toward `target` by steps, at most `most_steps` of them: (last node, reached).
  std::pair<std::size_t, bool> grow(Tree& tree, const double* target, double most_steps,
                                    bool target_root) {
    const std::size_t n = p_.n;
    const std::size_t near = tree.nearest(target);
    const double* from = tree.at(near);
    double length = 0;
    for (std::size_t i = 0; i < n; ++i) length += (target[i] - from[i]) * (target[i] - from[i]);
    length = std::sqrt(length);
    if (length == 0.0) return {near, true};
    const double reach = std::min(length, most_steps * o_.step);
    const auto count = static_cast<std::size_t>(std::max(1.0, std::ceil(reach / o_.step)));
    const double scale = reach / length / static_cast<double>(count);
    // The growth's end, and how much of the way to it is proven (its pieces in order).
    std::vector<double>& point = point_;
    point.resize(n);
    const bool whole = reach == length;
    for (std::size_t i = 0; i < n; ++i)
      point[i] = whole ? target[i] : from[i] + reach / length * (target[i] - from[i]);
    // Step k's node (1 <= k <= count), on the line from the base.
    const auto node = [&](std::size_t k, double* row) {
      const double* base = tree.at(near);  // read again: the tree's storage moves as it grows
      for (std::size_t i = 0; i < n; ++i)
        row[i] = k == count && whole
                     ? target[i]
                     : base[i] + static_cast<double>(k) * scale * (target[i] - base[i]);
    };
    std::size_t steps = 0;
    // Lazy, from a root too (its proof, Motion::check, halves to every level near both
    // ends: a tight end of the problem is proven as deep as an eager growth would), and no
    // more after kLazyFailures failed proofs.
    const bool lazy = o_.lazy && failures_ < kLazyFailures;
    if (lazy) {  // every kLazyEvery-th node and the last, up to the first that collides
      const std::size_t m = (count + kLazyEvery - 1) / kLazyEvery;
      rows_.resize(m * n);
      for (std::size_t r = 0; r < m; ++r)
        node(std::min((r + 1) * kLazyEvery, count), &rows_[r * n]);
      const std::ptrdiff_t free = motion_.first_colliding(rows_.data(), m);
      steps = free <= 0 ? 0 : std::min(static_cast<std::size_t>(free) * kLazyEvery, count);
    } else {  // the steps inside the proven part of the motion
      double proven = 0;
      // Deep refinement only at a root, or toward the other tree's root (motion.hpp).
      const int tight =
          (near == 0 ? Motion::kStart : 0) | (whole && target_root ? Motion::kEnd : 0);
      motion_.prefix(from, point.data(), proven, tight);
      steps = proven >= 1.0 ? count
                            : static_cast<std::size_t>(std::floor(
                                  proven * static_cast<double>(count) * (1 - 1e-12)));
    }
    std::size_t last = near;
    const auto id = static_cast<std::int64_t>(tree.base.size());
    if (steps > 0) {
      tree.base.push_back(near);
      tree.steps.push_back(static_cast<std::uint32_t>(count));
      tree.to.insert(tree.to.end(), point.begin(), point.end());
      tree.first.push_back(tree.size());
      tree.proven.push_back(lazy ? 0 : static_cast<std::uint32_t>(steps));
      tree.eager.push_back(!lazy);
    }
    rows_.resize(n);
    for (std::size_t k = 1; k <= steps; ++k) {
      node(k, rows_.data());
      tree.q.insert(tree.q.end(), rows_.begin(), rows_.end());
      tree.dead.push_back(0);
      tree.parent.push_back(static_cast<std::int64_t>(last));
      tree.line.push_back(id);
      tree.step.push_back(static_cast<std::uint32_t>(k));
      last = tree.size() - 1;
      ++trees_size_;
    }
    if (steps < count) return {last, false};
    return {last, reach == length};
  }

  // Before the trees: the path through one via, the ends' middle with the first joint (the
  // base's, which swings the arm around upright obstacles) moved by kViaReach of its
  // sampling range up, then down, then twice as far; each leg proven as one motion. A
  // blocked line beside one obstacle is often passed so for two motions' checks, where
  // the trees ask for more. Each via tried counts as an iteration (the trees' turns do
  // not depend on them); a path found so has 3 nodes (the ends and the via).
  bool vias(std::vector<double>& path, Stats& stats) {
    const std::size_t n = p_.n;
    if (n == 0) return false;  // never blocked: its one configuration is free
    std::vector<double> via(n);
    for (std::size_t c = 0; c < kVias; ++c) {
      if (motion_.stopped()) return false;
      ++stats.iterations;
      for (std::size_t i = 0; i < n; ++i) via[i] = 0.5 * (p_.start[i] + p_.goal[i]);
      const double reach = (c % 2 == 0 ? 1.0 : -1.0) * kViaReach *
                           static_cast<double>(c / 2 + 1) * (p_.upper[0] - p_.lower[0]);
      via[0] = std::clamp(via[0] + reach, p_.lower[0], p_.upper[0]);
      if (!motion_.at_margin(via.data())) continue;
      Verdict v = motion_.check(p_.start, via.data());
      if (v == Verdict::free) v = motion_.check(via.data(), p_.goal);
      if (v == Verdict::out_of_time) return false;
      if (v != Verdict::free) continue;
      path.assign(p_.start, p_.start + n);
      path.insert(path.end(), via.begin(), via.end());
      path.insert(path.end(), p_.goal, p_.goal + n);
      proofs_.assign(2, Proof{true, {}, {}, 1});
      greedy_refused_.assign(1, {0, 2});  // the straight line
      trees_size_ = 3;
      return true;
    }
    return false;
  }

  bool search(std::vector<double>& path, Stats& stats) {
    const std::size_t n = p_.n;
    Tree trees[2] = {Tree(n, p_.start), Tree(n, p_.goal)};
    trees_size_ = 2;
    std::vector<double> target(n);
    std::size_t turns = 0;
    for (;;) {
      if (motion_.stopped()) return false;
      if (trees_size_ * n > kMaxValues) return false;  // tiny steps: the trees are full
      ++stats.iterations;
      const bool forward = ++turns % 2 == 1;  // the vias' iterations do not count here
      Tree& a = trees[forward ? 0 : 1];
      Tree& b = trees[forward ? 1 : 0];
      for (std::size_t i = 0; i < n; ++i)
        target[i] = p_.lower[i] + rng_.uniform() * (p_.upper[i] - p_.lower[i]);
      const std::size_t node_a = grow(a, target.data(), o_.extend_steps, false).first;
      const std::vector<double> meet(a.at(node_a), a.at(node_a) + n);
      const auto [node_b, reached] =
          grow(b, meet.data(), static_cast<double>(o_.connect_steps), node_a == 0);
      if (!reached) continue;
      std::vector<std::size_t> from_a = a.branch(node_a), from_b = b.branch(node_b);
      // The start's tree's branch runs from its meeting node to the start: reversed.
      const std::vector<std::size_t>& start_side = forward ? from_a : from_b;
      const std::vector<std::size_t>& goal_side = forward ? from_b : from_a;
      Tree& start_tree = trees[0];
      Tree& goal_tree = trees[1];
      // The corners from the start to the goal, and the segment before each (after the
      // first): its tree and the corner at its far end from that tree's root.
      corners_.clear();
      owners_.clear();
      for (auto it = start_side.rbegin(); it != start_side.rend(); ++it) {
        corners_.push_back(start_tree.at(*it));
        if (it != start_side.rbegin()) owners_.emplace_back(&start_tree, *it);
      }
      for (std::size_t k = 1; k < goal_side.size(); ++k) {  // the meeting node once
        corners_.push_back(goal_tree.at(goal_side[k]));
        owners_.emplace_back(&goal_tree, goal_side[k - 1]);
      }
      path.clear();
      proofs_.clear();
      if (o_.lazy) {
        const int proof = prove(path);
        if (proof < 0) return false;  // out of time or cancelled
        if (proof == 0) {             // a segment failed: its tree was cut there
          if (failures_ == kLazyFailures) {
            trees[0].drop_unproven();
            trees[1].drop_unproven();
          }
          continue;
        }
        return true;
      }
      for (std::size_t k = 0; k < corners_.size(); ++k) {
        path.insert(path.end(), corners_[k], corners_[k] + n);
        if (k > 0) proofs_.push_back(owners_[k - 1].first->proof(owners_[k - 1].second));
      }
      return true;
    }
  }

  // The lazy search's proof of the path through the trees (corners_, owners_), which is the
  // greedy pass of shortcut.hpp at once: from each corner, the farthest later one that a
  // straight motion proven free reaches (the start to the goal, refused by the straight
  // line, not tried), else the segment of the tree to the next corner, proven as one motion
  // unless a proof of its line covers it already. The segments a shortcut skips are never
  // proven. 1: `path` and proofs_ set, greedy_refused_ the pairs refused (in the path's
  // indices); 0: a tree's segment failed, and its tree lost the nodes from the failure on
  // (its line's, and every node below them); -1: out of time or cancelled.
  int prove(std::vector<double>& path) {
    const std::size_t n = p_.n;
    const std::size_t count = corners_.size();
    Pairs refused;
    std::vector<std::size_t> kept{0};
    std::vector<Proof> proofs;
    for (std::size_t i = 0; i + 1 < count;) {
      std::size_t j = count - 1;
      for (; j > i + 1; --j) {
        if (i == 0 && j == count - 1) continue;  // the straight line: refused
        const auto t0 = Clock::now();
        const Verdict v = motion_.check(corners_[i], corners_[j]);
        greedy_seconds_ += seconds_since(t0);
        if (v == Verdict::free) break;
        if (v == Verdict::out_of_time) return -1;
        refused.emplace_back(i, j);
      }
      if (j > i + 1) {
        proofs.push_back(Proof{true, {}, {}, 1});
      } else {
        auto [tree, corner] = owners_[i];
        const auto l = static_cast<std::size_t>(tree->line[corner]);
        const std::uint32_t s = tree->step[corner];
        if (tree->proven[l] < s) {  // not proven as it grew, nor as a part of a proven segment
          // Serial: where it fails decides the cut, so it must not depend on the threads.
          const Verdict v =
              motion_.check(tree->at(tree->base[l]), tree->at(corner), Motion::kRefine, true);
          if (v == Verdict::out_of_time) return -1;
          if (v != Verdict::free) {
            // The nodes at or past the first piece not proven leave (the corner at least).
            const double keep = std::ceil(motion_.failed_at() * static_cast<double>(s)) - 1;
            tree->cut(corner, static_cast<std::uint32_t>(std::max(0.0, keep)));
            ++failures_;
            return 0;
          }
          tree->proven[l] = s;
        }
        proofs.push_back(tree->proof(corner));
      }
      i = j;
      kept.push_back(j);
    }
    // The refused pairs between corners kept, in the path's indices.
    greedy_refused_.clear();
    for (const auto& [a, b] : refused) {
      const auto ia = std::find(kept.begin(), kept.end(), a);
      const auto ib = std::find(kept.begin(), kept.end(), b);
      if (ia != kept.end() && ib != kept.end())
        greedy_refused_.emplace_back(static_cast<std::size_t>(ia - kept.begin()),
                                     static_cast<std::size_t>(ib - kept.begin()));
    }
    if (kept.size() >= 3) greedy_refused_.emplace_back(0, kept.size() - 1);
    for (const std::size_t k : kept) path.insert(path.end(), corners_[k], corners_[k] + n);
    proofs_ = std::move(proofs);
    return 1;
  }

  const Problem& p_;
  const Options& o_;
  Clock::time_point started_, search_end_, end_;
  Motion motion_;
  Rng rng_;
  std::vector<double> point_, rows_;
  std::vector<Proof> proofs_;  // how each segment of the path was proven
  std::vector<const double*> corners_;  // the path through the trees (search, prove)
  std::vector<std::pair<Tree*, std::size_t>> owners_;  // per segment: its tree, its far corner
  Pairs greedy_refused_;  // the lazy proof's refused pairs (prove)
  double greedy_seconds_ = 0;  // [s] in the lazy proof's shortcuts (prove)
  std::size_t trees_size_ = 0;
  std::size_t failures_ = 0;  // the lazy search's failed proofs
};

}  // namespace

Result plan(const Problem& problem, const Options& options, Cancel* cancel) {
  Planner planner(problem, options, cancel, Clock::now());
  return planner.run();
}

}  // namespace cukekin::plan

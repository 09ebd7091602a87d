// Shortcuts and the final verification of a path (plan/shortcut.hpp).
#include "plan/shortcut.hpp"

#include <algorithm>
#include <utility>

namespace cukekin::plan {

namespace {

std::size_t count_of(const std::vector<double>& path, std::size_t n) { return path.size() / n; }

bool known(const Pairs& refused, std::size_t i, std::size_t j) {
  return std::find(refused.begin(), refused.end(), std::make_pair(i, j)) != refused.end();
}

// The pairs known refused on a path of k waypoints whose ends' straight motion was refused
// (`line_refused`): that one, (0, k - 1), whatever else changed.
Pairs fresh(std::size_t k, bool line_refused) {
  Pairs out;
  if (line_refused && k >= 3) out.emplace_back(0, k - 1);
  return out;
}

// The greedy pass: from each waypoint, the farthest later one it reaches (the pairs of
// `refused` not tried again; the ones it refuses added). False when it stopped at the
// deadline (the rest of the path kept as it was: free).
bool greedy(std::vector<double>& path, std::size_t n, Motion& motion, std::vector<Proof>& proofs,
            Pairs& refused) {
  const std::size_t k = count_of(path, n);
  std::vector<double> out(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(n));
  std::vector<Proof> out_proofs;
  std::vector<std::size_t> kept{0};  // the old index of each waypoint kept
  std::size_t i = 0;
  bool done = true;
  while (i + 1 < k) {
    std::size_t j = k - 1;
    while (j > i + 1) {
      if (!known(refused, i, j)) {
        if (motion.check(&path[i * n], &path[j * n]) == Verdict::free) break;
        if (motion.stopped()) {  // out of time: the rest as it is (free)
          done = false;
          break;
        }
        refused.emplace_back(i, j);
      }
      --j;
    }
    if (!done) {
      out.insert(out.end(), path.begin() + static_cast<std::ptrdiff_t>((i + 1) * n), path.end());
      out_proofs.insert(out_proofs.end(), proofs.begin() + static_cast<std::ptrdiff_t>(i),
                        proofs.end());
      for (std::size_t r = i + 1; r < k; ++r) kept.push_back(r);
      break;
    }
    out.insert(out.end(), path.begin() + static_cast<std::ptrdiff_t>(j * n),
               path.begin() + static_cast<std::ptrdiff_t>((j + 1) * n));
    out_proofs.push_back(j == i + 1 ? std::move(proofs[i]) : Proof{true, {}, {}, 1});
    kept.push_back(j);
    i = j;
  }
  // The refused pairs between waypoints kept, in the new indices.
  Pairs renamed;
  for (const auto& [a, b] : refused) {
    const auto ia = std::find(kept.begin(), kept.end(), a);
    const auto ib = std::find(kept.begin(), kept.end(), b);
    if (ia != kept.end() && ib != kept.end())
      renamed.emplace_back(static_cast<std::size_t>(ia - kept.begin()),
                           static_cast<std::size_t>(ib - kept.begin()));
  }
  refused = std::move(renamed);
  path = std::move(out);
  proofs = std::move(out_proofs);
  return done;
}

}  // namespace

void shortcut(std::vector<double>& path, std::size_t n, Motion& motion, Rng& rng,
              std::size_t attempts, std::vector<Proof>& proofs, bool line_refused,
              const Pairs* greedy_done) {
  // The pairs (i, j) refused since the path last changed: not tried again.
  Pairs refused = greedy_done != nullptr ? *greedy_done : fresh(count_of(path, n), line_refused);
  // The greedy pass first: the random attempts then work on a path of few waypoints, where
  // they are few and cheap (each success on the long tree path cost a whole motion).
  if (greedy_done == nullptr && !greedy(path, n, motion, proofs, refused)) return;
  bool changed = false;
  for (std::size_t attempt = 0; attempt < attempts; ++attempt) {
    const std::size_t k = count_of(path, n);
    // Every pair two or more apart refused: nothing left to try.
    if (k <= 2 || refused.size() >= (k - 1) * (k - 2) / 2 || motion.stopped()) break;
    std::size_t i = static_cast<std::size_t>(rng.below(k));
    std::size_t j = static_cast<std::size_t>(rng.below(k - 1));
    if (j >= i) ++j;
    if (i > j) std::swap(i, j);
    if (j - i < 2 || known(refused, i, j)) continue;
    if (motion.check(&path[i * n], &path[j * n]) == Verdict::free) {
      path.erase(path.begin() + static_cast<std::ptrdiff_t>((i + 1) * n),
                 path.begin() + static_cast<std::ptrdiff_t>(j * n));
      proofs.erase(proofs.begin() + static_cast<std::ptrdiff_t>(i + 1),
                   proofs.begin() + static_cast<std::ptrdiff_t>(j));
      proofs[i] = Proof{true, {}, {}, 1};
      refused = fresh(count_of(path, n), line_refused);
      changed = true;
    } else if (!motion.stopped()) {  // a check cut short by the deadline refuses nothing
      refused.emplace_back(i, j);
    }
  }
  // The random shortcuts changed the path: the greedy pass once more on what they left.
  if (changed) greedy(path, n, motion, proofs, refused);
}

bool verify(const std::vector<double>& path, std::size_t n, Motion& motion,
            const std::vector<Proof>& proofs, bool& blocked) {
  blocked = false;
  for (std::size_t s = 0; s + 1 < count_of(path, n); ++s) {
    const Proof& proof = proofs[s];
    if (proof.whole) continue;
    const Verdict v = motion.replay(proof.from.data(), proof.to.data(), proof.upto);
    if (v == Verdict::out_of_time) return false;
    if (v != Verdict::free) {
      blocked = true;
      return false;
    }
  }
  return true;
}

}  // namespace cukekin::plan

// Shortcuts and the final verification of a path (plan/shortcut.hpp).
#include "plan/shortcut.hpp"

#include <algorithm>
#include <utility>

namespace cukekin::plan {

namespace {

std::size_t count_of(const std::vector<double>& path, std::size_t n) { return path.size() / n; }

}  // namespace

void shortcut(std::vector<double>& path, std::size_t n, Motion& motion, Rng& rng,
              std::size_t attempts, std::vector<Proof>& proofs) {
  // The pairs (i, j) refused since the path last changed: not tried again.
  std::vector<std::pair<std::size_t, std::size_t>> refused;
  for (std::size_t attempt = 0; attempt < attempts; ++attempt) {
    const std::size_t k = count_of(path, n);
    // Every pair two or more apart refused: nothing left to try.
    if (k <= 2 || refused.size() >= (k - 1) * (k - 2) / 2 || motion.stopped()) break;
    std::size_t i = static_cast<std::size_t>(rng.below(k));
    std::size_t j = static_cast<std::size_t>(rng.below(k - 1));
    if (j >= i) ++j;
    if (i > j) std::swap(i, j);
    if (j - i < 2) continue;
    if (std::find(refused.begin(), refused.end(), std::make_pair(i, j)) != refused.end())
      continue;
    if (motion.check(&path[i * n], &path[j * n]) == Verdict::free) {
      path.erase(path.begin() + static_cast<std::ptrdiff_t>((i + 1) * n),
                 path.begin() + static_cast<std::ptrdiff_t>(j * n));
      proofs.erase(proofs.begin() + static_cast<std::ptrdiff_t>(i + 1),
                   proofs.begin() + static_cast<std::ptrdiff_t>(j));
      proofs[i] = Proof{true, {}, {}, 1};
      refused.clear();
    } else {
      refused.emplace_back(i, j);
    }
  }
  // The greedy pass: from each waypoint, the farthest one it reaches.
  const std::size_t k = count_of(path, n);
  std::vector<double> out(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(n));
  std::vector<Proof> out_proofs;
  std::size_t i = 0;
  while (i + 1 < k) {
    std::size_t j = k - 1;
    while (j > i + 1 &&
           (std::find(refused.begin(), refused.end(), std::make_pair(i, j)) != refused.end() ||
            motion.check(&path[i * n], &path[j * n]) != Verdict::free)) {
      if (motion.stopped()) {  // out of time: the rest as it is (free)
        out.insert(out.end(), path.begin() + static_cast<std::ptrdiff_t>((i + 1) * n),
                   path.end());
        out_proofs.insert(out_proofs.end(), proofs.begin() + static_cast<std::ptrdiff_t>(i),
                         proofs.end());
        path = std::move(out);
        proofs = std::move(out_proofs);
        return;
      }
      --j;
    }
    out.insert(out.end(), path.begin() + static_cast<std::ptrdiff_t>(j * n),
               path.begin() + static_cast<std::ptrdiff_t>((j + 1) * n));
    out_proofs.push_back(j == i + 1 ? std::move(proofs[i]) : Proof{true, {}, {}, 1});
    i = j;
  }
  path = std::move(out);
  proofs = std::move(out_proofs);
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

// Shortcuts and the final verification of a path (plan/shortcut.hpp).
#include "plan/shortcut.hpp"

#include <algorithm>
#include <utility>

namespace cukekin::plan {

namespace {

std::size_t count_of(const std::vector<double>& path, std::size_t n) { return path.size() / n; }

}  // namespace

void shortcut(std::vector<double>& path, std::size_t n, Motion& motion, Rng& rng,
              std::size_t attempts, std::vector<bool>& whole) {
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
      whole.erase(whole.begin() + static_cast<std::ptrdiff_t>(i + 1),
                  whole.begin() + static_cast<std::ptrdiff_t>(j));
      whole[i] = true;
      refused.clear();
    } else {
      refused.emplace_back(i, j);
    }
  }
  // The greedy pass: from each waypoint, the farthest one it reaches.
  const std::size_t k = count_of(path, n);
  std::vector<double> out(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(n));
  std::vector<bool> out_whole;
  std::size_t i = 0;
  while (i + 1 < k) {
    std::size_t j = k - 1;
    while (j > i + 1 &&
           (std::find(refused.begin(), refused.end(), std::make_pair(i, j)) != refused.end() ||
            motion.check(&path[i * n], &path[j * n]) != Verdict::free)) {
      if (motion.stopped()) {  // out of time: the rest as it is (free)
        out.insert(out.end(), path.begin() + static_cast<std::ptrdiff_t>((i + 1) * n),
                   path.end());
        out_whole.insert(out_whole.end(), whole.begin() + static_cast<std::ptrdiff_t>(i),
                         whole.end());
        path = std::move(out);
        whole = std::move(out_whole);
        return;
      }
      --j;
    }
    out.insert(out.end(), path.begin() + static_cast<std::ptrdiff_t>(j * n),
               path.begin() + static_cast<std::ptrdiff_t>((j + 1) * n));
    out_whole.push_back(j == i + 1 ? bool(whole[i]) : true);
    i = j;
  }
  path = std::move(out);
  whole = std::move(out_whole);
}

bool verify(std::vector<double>& path, std::size_t n, Motion& motion,
            const std::vector<bool>& whole, bool& blocked) {
  blocked = false;
  std::vector<double> out(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(n));
  const std::size_t k = count_of(path, n);
  for (std::size_t s = 0; s + 1 < k; ++s) {
    // A stack of sub-segments [a, b] of segment s, as fractions, the first on top.
    std::vector<std::pair<double, double>> todo{{0.0, 1.0}};
    const double* a = &path[s * n];
    const double* b = &path[(s + 1) * n];
    if (whole[s]) {
      out.insert(out.end(), b, b + n);
      continue;
    }
    std::vector<double> from(n), to(n);
    while (!todo.empty()) {
      const auto [t0, t1] = todo.back();
      todo.pop_back();
      for (std::size_t i = 0; i < n; ++i) {
        // The ends exactly (a split's end is the same bits for both halves).
        from[i] = t0 == 0.0 ? a[i] : a[i] + t0 * (b[i] - a[i]);
        to[i] = t1 == 1.0 ? b[i] : a[i] + t1 * (b[i] - a[i]);
      }
      const Verdict v = motion.check(from.data(), to.data(), Motion::kRefine + 1);
      if (v == Verdict::out_of_time) return false;
      if (v == Verdict::free) {
        out.insert(out.end(), to.begin(), to.end());
        continue;
      }
      if (v == Verdict::blocked || t1 - t0 < 1.0 / 1024) {
        blocked = true;
        return false;
      }
      const double m = 0.5 * (t0 + t1);
      todo.emplace_back(m, t1);
      todo.emplace_back(t0, m);
    }
  }
  path = std::move(out);
  return true;
}

}  // namespace cukekin::plan

// Fork-safe parallel loops: threads are started for one call and joined before it
// returns, so no pool, no global state and nothing for a fork()ed child to inherit.
#pragma once

#include <sched.h>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <thread>
#include <vector>

namespace cukekin {

// The cores this process may run on (its affinity mask), capped by the
// CUKEKIN_NUM_THREADS environment variable when that is a positive integer.
inline std::size_t worker_count() {
  std::size_t n = std::max(1u, std::thread::hardware_concurrency());
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    n = std::max<std::size_t>(1, static_cast<std::size_t>(CPU_COUNT(&set)));
  }
  if (const char* env = std::getenv("CUKEKIN_NUM_THREADS")) {
    const long cap = std::strtol(env, nullptr, 10);
    if (cap > 0) n = std::min<std::size_t>(n, static_cast<std::size_t>(cap));
  }
  return n;
}

// Calls body(lo, hi) over [0, n) in contiguous pieces of at least `grain` rows,
// on up to worker_count() threads, the calling thread included. The body must not
// throw (kernels report a status per row instead).
template <class Body>
void parallel_for(std::size_t n, std::size_t grain, const Body& body) {
  if (n == 0) return;
  const std::size_t pieces = std::min(worker_count(), std::max<std::size_t>(1, n / std::max<std::size_t>(1, grain)));
  if (pieces <= 1) {
    body(std::size_t{0}, n);
    return;
  }
  const std::size_t step = (n + pieces - 1) / pieces;
  std::vector<std::thread> threads;
  threads.reserve(pieces - 1);
  for (std::size_t k = 1; k < pieces; ++k) {
    const std::size_t lo = k * step;
    const std::size_t hi = std::min(n, lo + step);
    if (lo >= hi) break;
    try {
      threads.emplace_back([&body, lo, hi] { body(lo, hi); });
    } catch (...) {  // no thread to be had (limits): do the piece here
      body(lo, hi);
    }
  }
  body(std::size_t{0}, std::min(n, step));
  for (auto& t : threads) t.join();
}

}  // namespace cukekin

// Fork-safe parallel loops: threads are started for one call and joined before it
// returns, so no pool, no global state and nothing for a fork()ed child to inherit.
#pragma once

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "common/cancel.hpp"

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

// Calls body(lo, hi) over [0, n) in contiguous chunks of at least `grain` rows, on up
// to worker_count() threads, the calling thread included. The chunks are handed out
// in order from a shared counter (about kChunksPerThread per thread), so a thread
// that a busy core holds back, or rows that cost more than others (an IK target out
// of reach), leave their share to the others instead of holding the call up. A row's
// result must depend on that row alone. Kernels report a status per row instead of
// throwing; should a body throw all the same (a library it calls, std::bad_alloc), the
// first exception stops the handing out of chunks, every thread is joined, and it is
// rethrown on the calling thread (an exception leaving a std::thread would end the process).
inline constexpr std::size_t kChunksPerThread = 16;

// With a Cancel (common/cancel.hpp), each thread asks it before every chunk, and the call
// returns early once it says stop (the rows not done are left as they were); the rows are
// then chunked on one thread too, so that the caller polls while it works. A chunk is
// then also kept to about kCancelChunk of work, whatever the batch's size: each thread
// starts at `grain` rows and doubles its chunk while one takes less than half of that
// (halving it when one takes more than twice), so Ctrl-C waits for at most a few such
// chunks (a 16M-row batch's 1/32 share took 0.2-0.4 s). A clock read per chunk of
// milliseconds costs nothing measurable. Once the calling thread has no chunk left it
// keeps polling while it waits for the others (only it may poll: the others only read the
// flag), so a slow last chunk on another thread does not hide Ctrl-C until it ends.
inline constexpr auto kCancelChunk = std::chrono::milliseconds(2);

template <class Body>
void parallel_for(std::size_t n, std::size_t grain, const Body& body, Cancel* cancel = nullptr) {
  if (n == 0) return;
  grain = std::max<std::size_t>(1, grain);
  const std::size_t pieces = std::min(worker_count(), std::max<std::size_t>(1, n / grain));
  if (pieces <= 1 && cancel == nullptr) {
    body(std::size_t{0}, n);
    return;
  }
  const std::size_t most = std::max(grain, (n + pieces * kChunksPerThread - 1) / (pieces * kChunksPerThread));
  std::atomic<std::size_t> next{0};
  const auto work = [&body, &next, n, grain, most, cancel] {
    using Clock = std::chrono::steady_clock;
    std::size_t chunk = cancel == nullptr ? most : grain;
    for (;;) {
      if (cancel_requested(cancel)) return;
      const std::size_t lo = next.fetch_add(chunk, std::memory_order_relaxed);
      if (lo >= n) return;
      if (cancel == nullptr) {
        body(lo, std::min(n, lo + chunk));
        continue;
      }
      const auto start = Clock::now();
      body(lo, std::min(n, lo + chunk));
      const auto took = Clock::now() - start;
      if (took < kCancelChunk / 2) {
        chunk = std::min(most, 2 * chunk);
      } else if (took > 2 * kCancelChunk) {
        chunk = std::max(grain, chunk / 2);
      }
    }
  };
  std::mutex mutex;
  std::condition_variable done;
  std::size_t running = 0;      // guarded by mutex
  std::exception_ptr failure;  // the first exception a body threw; guarded by mutex
  const auto guarded = [&work, &mutex, &failure, &next, n] {
    try {
      work();
    } catch (...) {
      next.store(n, std::memory_order_relaxed);  // no further chunk for anyone
      const std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
    }
  };
  const auto worker = [&guarded, &mutex, &done, &running] {
    guarded();
    {
      const std::lock_guard<std::mutex> lock(mutex);
      --running;
    }
    done.notify_one();
  };
  std::vector<std::thread> threads;
  threads.reserve(pieces - 1);
  for (std::size_t k = 1; k < pieces; ++k) {
    try {
      {
        const std::lock_guard<std::mutex> lock(mutex);
        ++running;
      }
      threads.emplace_back(worker);
    } catch (...) {  // no thread to be had (limits): the others take its chunks
      const std::lock_guard<std::mutex> lock(mutex);
      --running;
      break;
    }
  }
  guarded();
  if (cancel != nullptr) {
    std::unique_lock<std::mutex> lock(mutex);
    while (!done.wait_for(lock, Cancel::kPollInterval, [&running] { return running == 0; })) {
      lock.unlock();
      cancel->requested();  // the caller's poll; the others see its flag before their next row
      lock.lock();
    }
  }
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace cukekin

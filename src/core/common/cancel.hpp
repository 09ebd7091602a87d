// Cancelling a long call (Ctrl-C) from inside a kernel that runs without the GIL.
//
// The binding makes one Cancel per call on its own thread and gives the kernel a pointer
// (nullptr: not cancellable). A kernel asks requested() between pieces of work (a start of
// the numerical IK, a chunk of rows): on the calling thread that runs poll(context) at most
// every kPollInterval (the binding's poll takes the GIL and runs Python's signal handlers);
// on the other threads it only reads the flag. Once it is true the kernel leaves the rows
// it has not done unspecified and returns; the binding raises (bindings/interrupt.hpp).
#pragma once

#include <atomic>
#include <chrono>
#include <thread>

namespace cukekin {

struct Cancel {
  static constexpr auto kPollInterval = std::chrono::milliseconds(10);

  std::atomic<bool> stop{false};
  bool (*poll)(void*) = nullptr;  // true: stop (called on the caller's thread only)
  void* context = nullptr;
  std::thread::id caller = std::this_thread::get_id();
  std::chrono::steady_clock::time_point last_poll{};  // written by the caller's thread only

  bool requested() {
    if (poll != nullptr && std::this_thread::get_id() == caller) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_poll >= kPollInterval) {
        last_poll = now;
        if (poll(context)) stop.store(true, std::memory_order_relaxed);
      }
    }
    return stop.load(std::memory_order_relaxed);
  }
};

// Whether a kernel given `cancel` (maybe nullptr) should stop now.
inline bool cancel_requested(Cancel* cancel) { return cancel != nullptr && cancel->requested(); }

}  // namespace cukekin

// Ctrl-C for the bindings: a common/cancel.hpp Cancel whose poll runs Python's signal
// handlers. Make it on the calling thread while holding the GIL, pass &cancel to the kernel
// inside the gil_scoped_release block, and call raise_if_stopped() once the GIL is back.
#pragma once

#include <Python.h>
#include <nanobind/nanobind.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "common/cancel.hpp"

namespace cukekin::bindings {

// Shutting down: CPython (up to 3.13) ends a thread that asks for the GIL once the
// interpreter finalizes with pthread_exit, whose unwinding through these C++ frames aborts
// the process (std::terminate: a daemon thread's batch at exit). So at exit (an atexit
// callback, before finalizing) the polls of the other threads are let finish, and from then
// on those threads wait in the poll, never asking for the GIL, until the process ends (as
// CPython 3.14 makes such a thread wait itself).
struct ExitWatch {
  std::atomic<int> polls{0};  // polls that may be asking for the GIL
  std::atomic<bool> exiting{false};
  std::atomic<std::thread::id> exit_thread{};  // the thread that runs the atexit callbacks
};

inline ExitWatch& exit_watch() {
  static ExitWatch watch;
  return watch;
}

// The atexit callback (GIL held): no poll asks for the GIL after it, but on its own thread.
inline void stop_polls_at_exit() {
  ExitWatch& w = exit_watch();
  w.exit_thread.store(std::this_thread::get_id());
  w.exiting.store(true);
  nanobind::gil_scoped_release release;  // the polls now asking for it finish
  while (w.polls.load() != 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

// The poll: take the GIL, run the signal handlers; true when one raised (Ctrl-C's
// KeyboardInterrupt, or what a user's handler raised). The exception stays set in the
// calling thread's state for raise_if_stopped.
inline bool python_interrupted(void*) {
  ExitWatch& w = exit_watch();
  w.polls.fetch_add(1);
  if (w.exiting.load() && w.exit_thread.load() != std::this_thread::get_id()) {
    w.polls.fetch_sub(1);
    for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  bool raised = false;
  {
    nanobind::gil_scoped_acquire gil;
    raised = PyErr_CheckSignals() != 0;
  }
  w.polls.fetch_sub(1);
  return raised;
}

// Registers stop_polls_at_exit with Python's atexit, once per extension module (GIL held).
inline void watch_exit() {
  static const bool registered = [] {
    nanobind::module_::import_("atexit").attr("register")(nanobind::cpp_function(&stop_polls_at_exit));
    return true;
  }();
  (void)registered;
}

// nanobind::gil_scoped_release whose end keeps the exit protocol of the polls: a kernel that
// returns on another thread once the interpreter is exiting would take the GIL while it
// finalizes (CPython's pthread_exit through these frames: std::terminate), so it waits there
// for ever instead; one that started taking it before the exit is waited for by
// stop_polls_at_exit, as a poll is.
class Released {
 public:
  Released() : state_(PyEval_SaveThread()) {}
  Released(const Released&) = delete;
  Released& operator=(const Released&) = delete;
  ~Released() {
    ExitWatch& w = exit_watch();
    w.polls.fetch_add(1);
    if (w.exiting.load() && w.exit_thread.load() != std::this_thread::get_id()) {
      w.polls.fetch_sub(1);
      for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
    }
    PyEval_RestoreThread(state_);
    w.polls.fetch_sub(1);
  }

 private:
  PyThreadState* state_;
};

struct Interrupt : Cancel {
  Interrupt() {
    watch_exit();
    poll = &python_interrupted;
  }
  // With the GIL held, after the kernel returned: raise what the poll caught.
  void raise_if_stopped() const {
    if (stop.load(std::memory_order_relaxed)) throw nanobind::python_error();
  }
};

}  // namespace cukekin::bindings

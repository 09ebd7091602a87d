// Ctrl-C for the bindings: a common/cancel.hpp Cancel whose poll runs Python's signal
// handlers. Make it on the calling thread while holding the GIL, pass &cancel to the kernel
// inside the gil_scoped_release block, and call raise_if_stopped() once the GIL is back.
#pragma once

#include <Python.h>
#include <nanobind/nanobind.h>

#include "common/cancel.hpp"

namespace cukekin::bindings {

// The poll: take the GIL, run the signal handlers; true when one raised (Ctrl-C's
// KeyboardInterrupt, or what a user's handler raised). The exception stays set in the
// calling thread's state for raise_if_stopped.
inline bool python_interrupted(void*) {
  nanobind::gil_scoped_acquire gil;
  return PyErr_CheckSignals() != 0;
}

struct Interrupt : Cancel {
  Interrupt() { poll = &python_interrupted; }
  // With the GIL held, after the kernel returned: raise what the poll caught.
  void raise_if_stopped() const {
    if (stop.load(std::memory_order_relaxed)) throw nanobind::python_error();
  }
};

}  // namespace cukekin::bindings

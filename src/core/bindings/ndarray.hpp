// The nanobind array types and the size check shared by the bindings that take whole
// arrays (pin.cpp, collision.cpp): C-contiguous float64 on the CPU, shapes checked here,
// values checked by the Python layer.
#pragma once

#include <nanobind/ndarray.h>

#include <stdexcept>

namespace cukekin::bindings {

template <class T>
using In = nanobind::ndarray<const T, nanobind::c_contig, nanobind::device::cpu>;
template <class T>
using Out = nanobind::ndarray<T, nanobind::c_contig, nanobind::device::cpu>;

// A size the caller got wrong: ValueError, with what was expected.
inline void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace cukekin::bindings

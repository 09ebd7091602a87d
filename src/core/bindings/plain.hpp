// One plain row of Python input, read without nanobind's ndarray machinery (which goes
// through __dlpack__: microseconds a call, more than a single row's work). Shared by the
// single-target and single-configuration entry points of the submodules of cukekin._core;
// each submodule's bind function calls numpy's import_array.
#pragma once

#ifndef NPY_NO_DEPRECATED_API
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#endif
#include <numpy/arrayobject.h>

#include <nanobind/nanobind.h>

#include <cmath>
#include <cstddef>
#include <cstring>

namespace cukekin::bindings {

// The n doubles of `o`: in place when it is a contiguous float64 ndarray of shape (n,)
// (aligned, native byte order), copied into `scratch` when it is a list or tuple of n
// Python floats, or (`any_stride`) a strided such array; nullptr for anything else (the
// caller's general path validates it).
inline const double* plain_row(PyObject* o, std::size_t n, double* scratch,
                               bool any_stride = false) {
  if (PyArray_CheckExact(o)) {
    auto* a = reinterpret_cast<PyArrayObject*>(o);
    if (PyArray_TYPE(a) != NPY_DOUBLE || PyArray_NDIM(a) != 1 ||
        PyArray_DIM(a, 0) != static_cast<npy_intp>(n) || !PyArray_ISALIGNED(a) ||
        !PyArray_ISNOTSWAPPED(a))
      return nullptr;
    const char* data = static_cast<const char*>(PyArray_DATA(a));
    const npy_intp stride = PyArray_STRIDE(a, 0);
    if (stride == static_cast<npy_intp>(sizeof(double))) return reinterpret_cast<const double*>(data);
    if (!any_stride) return nullptr;
    for (std::size_t i = 0; i < n; ++i)
      std::memcpy(scratch + i, data + static_cast<npy_intp>(i) * stride, sizeof(double));
    return scratch;
  }
  if ((PyList_CheckExact(o) || PyTuple_CheckExact(o)) &&
      PySequence_Fast_GET_SIZE(o) == static_cast<Py_ssize_t>(n)) {
    PyObject** items = PySequence_Fast_ITEMS(o);
    for (std::size_t i = 0; i < n; ++i) {
      if (!PyFloat_CheckExact(items[i])) return nullptr;
      scratch[i] = PyFloat_AS_DOUBLE(items[i]);
    }
    return scratch;
  }
  return nullptr;
}

inline bool all_finite(const double* values, std::size_t n) {
  bool finite = true;
  for (std::size_t i = 0; i < n; ++i) finite &= std::isfinite(values[i]);
  return finite;
}

// The single-configuration entry point of every module: the n values of a plain `q`
// (plain_row) through `kernel(values, out)` (the batch kernel with one row: the same
// code and bits as a batch) into a new float64 array of `ndim` dimensions (d0) or
// (d0, d1). Returns nullptr when q is not plain, not finite or longer than kMaxJoints
// (the caller returns None: its general path validates and raises), and throws
// nanobind's python_error when numpy cannot allocate.
inline constexpr std::size_t kMaxJoints = 256;

template <class Kernel>
PyObject* single(PyObject* q, std::size_t n, int ndim, npy_intp d0, npy_intp d1, Kernel kernel) {
  double scratch[kMaxJoints];
  const double* values = n <= kMaxJoints ? plain_row(q, n, scratch) : nullptr;
  if (values == nullptr || !all_finite(values, n)) return nullptr;
  npy_intp dims[2] = {d0, d1};
  PyObject* out = PyArray_SimpleNew(ndim, dims, NPY_DOUBLE);
  if (out == nullptr) throw nanobind::python_error();
  kernel(values, static_cast<double*>(PyArray_DATA(reinterpret_cast<PyArrayObject*>(out))));
  return out;
}

}  // namespace cukekin::bindings

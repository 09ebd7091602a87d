// The one array reader of every binding: In<T> (read) and Out<T> (written), C-contiguous
// arrays of T on the CPU, shapes checked by the binding (require), values by the Python
// layer. A C-contiguous, aligned, native-order numpy array of T is read through numpy's C
// API, in place: nanobind's ndarray import goes through __dlpack__, about a microsecond
// an argument, more than a small batch's work. Anything else goes through nanobind's
// ndarray caster (its conversions of an input, never of an output, and its errors), so a
// binding sees one type either way.
// In<T, N> and Out<T, N> also require N dimensions.
#pragma once

#ifndef NPY_NO_DEPRECATED_API
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#endif
#include <numpy/arrayobject.h>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <type_traits>

namespace cukekin::bindings {

namespace detail {

template <class T>
constexpr int npy_type() {
  using U = std::remove_const_t<T>;
  if constexpr (std::is_same_v<U, double>) return NPY_DOUBLE;
  if constexpr (std::is_same_v<U, float>) return NPY_FLOAT;
  if constexpr (std::is_same_v<U, std::int8_t>) return NPY_INT8;
  if constexpr (std::is_same_v<U, std::uint8_t>) return NPY_UINT8;
  if constexpr (std::is_same_v<U, std::int32_t>) return NPY_INT32;
  if constexpr (std::is_same_v<U, std::int64_t>) return NPY_INT64;
  static_assert(std::is_arithmetic_v<U>, "In/Out: an arithmetic element type");
  return -1;
}

// nanobind's own array type of the same meaning: the fallback reader and the name in
// the signatures (so the stubs read as nanobind's).
template <class T, int N>
using NbArray = std::conditional_t<
    (N < 0), nanobind::ndarray<T, nanobind::c_contig, nanobind::device::cpu>,
    nanobind::ndarray<T, nanobind::ndim<(N < 0 ? 0 : N)>, nanobind::c_contig, nanobind::device::cpu>>;

// numpy's C API table of this translation unit, imported on first use (the modules that
// call import_array themselves have it already).
inline bool numpy_ready() {
  if (PyArray_API != nullptr) return true;
  if (_import_array() < 0) {
    PyErr_Clear();
    return false;
  }
  return true;
}

}  // namespace detail

template <class T, int N = -1>
class Array {
 public:
  using Nb = detail::NbArray<T, N>;
  T* data() const { return data_; }
  std::size_t size() const { return size_; }
  std::size_t ndim() const { return ndim_; }
  std::size_t shape(std::size_t i) const {
    return numpy_ != nullptr ? static_cast<std::size_t>(PyArray_DIM(numpy_, static_cast<int>(i)))
                             : nb_->shape(i);
  }

  // A plain numpy array of T (aligned, native order, C-contiguous, writable if T is not
  // const, N dimensions if N >= 0), read in place; false for anything else.
  bool read_numpy(PyObject* o) {
    if (!PyArray_Check(o)) return false;
    auto* a = reinterpret_cast<PyArrayObject*>(o);
    if (PyArray_TYPE(a) != detail::npy_type<T>() || !PyArray_ISCARRAY_RO(a) || !PyArray_ISNOTSWAPPED(a) ||
        (!std::is_const_v<T> && !PyArray_ISWRITEABLE(a)) || (N >= 0 && PyArray_NDIM(a) != N))
      return false;
    numpy_ = a;
    data_ = static_cast<T*>(PyArray_DATA(a));
    size_ = static_cast<std::size_t>(PyArray_SIZE(a));
    ndim_ = static_cast<std::size_t>(PyArray_NDIM(a));
    return true;
  }

  void read_nb(Nb&& array) {
    nb_ = std::move(array);
    numpy_ = nullptr;
    data_ = nb_->data();
    size_ = nb_->size();
    ndim_ = nb_->ndim();
  }

 private:
  PyArrayObject* numpy_ = nullptr;  // borrowed: the call's argument outlives the call
  std::optional<Nb> nb_;
  T* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t ndim_ = 0;
};

template <class T, int N = -1>
using In = Array<const T, N>;
template <class T, int N = -1>
using Out = Array<T, N>;

// What a row kernel's binding returns: the first row of its q holding a NaN or an infinity
// (the kernel's finiteness proof, `row` < rows), or -1 when every number is finite.
inline long long row_or_none(std::size_t row, std::size_t rows) {
  return row < rows ? static_cast<long long>(row) : -1;
}

// A size the caller got wrong: ValueError, with what was expected.
inline void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace cukekin::bindings

namespace nanobind::detail {
template <class T, int N>
struct type_caster<cukekin::bindings::Array<T, N>> {
  using Arr = cukekin::bindings::Array<T, N>;
  using NbCaster = make_caster<typename Arr::Nb>;
  NB_TYPE_CASTER(Arr, NbCaster::Name)
  bool from_python(handle src, uint8_t flags, cleanup_list* cleanup) noexcept {
    if (cukekin::bindings::detail::numpy_ready() && value.read_numpy(src.ptr())) return true;
    // An output is never a converted copy (the kernel's writes would be lost): no
    // conversion for Out<T>, only for In<T>.
    const auto convert = static_cast<uint8_t>(cast_flags::convert);
    const uint8_t allowed = std::is_const_v<T> ? flags : static_cast<uint8_t>(flags & ~convert);
    NbCaster fallback;
    if (!fallback.from_python(src, allowed, cleanup)) return false;
    value.read_nb(std::move(fallback.value));
    return true;
  }
  static handle from_cpp(const Arr&, rv_policy, cleanup_list*) noexcept { return handle(); }
};
}  // namespace nanobind::detail

// cukekin._core.kin: forward kinematics, Jacobians and cycloidal trajectories.
//
// Thin bindings over src/core/kinematics and src/core/motion. The batch entry points
// take C-contiguous float64 arrays and preallocated outputs (the Python layer validates
// and allocates), release the GIL and split the rows over the cores with
// cukekin::parallel_for; the kinematics' return the first row of q holding a NaN or an
// infinity, or -1 (the kernel's own pass over q is the finiteness proof: the Python layer
// raises NonFiniteError from it, with no pass of its own). The single-configuration entry points (fk1, position1,
// jacobian1) read a plain float64 array or a list of
// floats directly and make their output with numpy's C API instead of nanobind's
// ndarray machinery, keep the GIL (the work is ~0.1 us, less than releasing it
// costs) and return None when q is not plain or not finite, so that the caller takes
// its general path (which validates and raises).
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <type_traits>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "bindings/interrupt.hpp"
#include "bindings/modules.hpp"
#include "bindings/ndarray.hpp"
#include "bindings/plain.hpp"
#include "common/blocks.hpp"
#include "common/output_pool.hpp"
#include "common/parallel.hpp"
#include "kinematics/cucumber.hpp"
#include "kinematics/dh.hpp"
#include "common/sincos.hpp"
#include "common/stream.hpp"
#include "motion/cycloid.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using cukekin::CucumberGeometry;
using cukekin::DHChain;

constexpr std::size_t kRowGrain = 8192;  // rows per thread at least

namespace cb = cukekin::bindings;
using Mat = cb::In<double, 2>;

using Rows = cb::In<double, 2>;
using Out3 = cb::Out<double, 3>;
using Out2 = cb::Out<double, 2>;
using Vec = cb::In<double, 1>;
using Cols = cb::In<double, 2>;

// One configuration through the batch kernel (rows = 1): bindings/plain.hpp's single;
// None when q is not plain or not finite.
template <class Kernel>
nb::object single(Kernel kernel, nb::handle q, std::size_t n, int ndim, npy_intp d0,
                  npy_intp d1) {
  PyObject* out = cukekin::bindings::single(
      q.ptr(), n, ndim, d0, d1,
      [&](const double* values, double* rows) { (void)kernel(values, std::size_t{1}, rows); });
  return out == nullptr ? nb::none() : nb::steal(out);
}

// The kernel over q's rows into out, split over the cores for big batches; returns the
// first row of q holding a NaN or an infinity, or -1 (bindings/ndarray.hpp's row_or_none).
template <class Kernel>
long long batch(Kernel kernel, const Rows& q, std::size_t n, double* out, std::size_t per_row,
                std::size_t out_rows) {
  if (q.shape(1) != n || out_rows != q.shape(0)) {
    throw std::invalid_argument("_core.kin: q and out do not match the chain");
  }
  const double* in = q.data();
  const bool stream = cukekin::stream_into(out, q.shape(0) * per_row);
  const std::size_t rows = q.shape(0);
  if (rows < 2 * kRowGrain) {  // one thread's work: no GIL release, no thread count
    return cb::row_or_none(kernel(in, rows, out, stream), rows);  // (worker_count() reads /sys)
  }
  cukekin::FirstRow bad(rows);
  cukekin::bindings::Interrupt interrupt;  // Ctrl-C stops a big batch between chunks
  {
    cukekin::bindings::Released release;
    cukekin::parallel_for(
        rows, kRowGrain,
        [&](std::size_t lo, std::size_t hi) {
          const std::size_t row = kernel(in + n * lo, hi - lo, out + per_row * lo, stream);
          if (row < hi - lo) bad.report(lo + row);
        },
        &interrupt);
  }
  interrupt.raise_if_stopped();
  return cb::row_or_none(bad.get(), rows);
}

void check_out(const Out3& out, std::size_t d1, std::size_t d2) {
  if (out.shape(1) != d1 || out.shape(2) != d2) {
    throw std::invalid_argument("_core.kin: out has the wrong shape");
  }
}

struct Cucumber {
  CucumberGeometry g;
  auto fk_kernel() const {
    return [this](const double* q, std::size_t r, double* o, bool stream = false) {
      return cukekin::cucumber_fk(g, q, r, o, stream);
    };
  }
  auto position_kernel() const {
    return [this](const double* q, std::size_t r, double* o, bool stream = false) {
      return cukekin::cucumber_position(g, q, r, o, stream);
    };
  }
  auto jacobian_kernel() const {
    return [this](const double* q, std::size_t r, double* o, bool stream = false) {
      return cukekin::cucumber_jacobian(g, q, r, o, stream);
    };
  }
};

struct DH {
  DHChain chain;
  auto fk_kernel() const {
    return [this](const double* q, std::size_t r, double* o, bool stream = false) {
      return cukekin::dh_fk(chain, q, r, o, stream);
    };
  }
  auto jacobian_kernel() const {
    return [this](const double* q, std::size_t r, double* o, bool stream = false) {
      return cukekin::dh_jacobian(chain, q, r, o, stream);
    };
  }
};

void copy_rows3x4(const Mat& m, double* dst, const char* name) {
  if (m.shape(0) != 4 || m.shape(1) != 4) {
    throw std::invalid_argument(std::string("_core.kin: ") + name + " must be 4x4");
  }
  for (std::size_t i = 0; i < 12; ++i) dst[i] = m.data()[i];
}

template <class Out>
void cycloid(Vec t, Vec t0, Vec duration, Cols q0, Cols step, Cols qf, Cols rate, Cols accel,
             cb::Out<Out, 3> q, cb::Out<Out, 3> dq, cb::Out<Out, 3> ddq) {
  const std::size_t b = q0.shape(0), j = q0.shape(1), n = t.shape(0);
  const bool fits = t0.shape(0) == b && duration.shape(0) == b;
  bool same = true;
  for (const Cols* m : {&step, &qf, &rate, &accel}) same &= m->shape(0) == b && m->shape(1) == j;
  for (const auto* o : {&q, &dq, &ddq}) {
    same &= o->shape(0) == b && o->shape(1) == j && o->shape(2) == n;
  }
  if (!fits || !same) throw std::invalid_argument("_core.kin.cycloid: shapes do not match");
  const cukekin::CycloidMoves moves{b,          j,           n,         t.data(),
                                    t0.data(),  duration.data(), q0.data(), step.data(),
                                    qf.data(),  rate.data(), accel.data()};
  Out* qp = q.data();
  Out* dqp = dq.data();
  Out* ddqp = ddq.data();
  cukekin::bindings::Interrupt interrupt;  // Ctrl-C stops a big call between chunks
  {
    cukekin::bindings::Released release;
    cukekin::cycloid_sample(moves, qp, dqp, ddqp, &interrupt);
  }
  interrupt.raise_if_stopped();
}

// The tracemalloc domain numpy traces its arrays' data in (numpy/_core/src/multiarray/
// alloc.h's NPY_TRACE_DOMAIN; not in its public headers).
constexpr unsigned int kNumpyTraceDomain = 389047;

// A C-contiguous, writeable float64 array of `shape` on a block of the output pool
// (common/output_pool.hpp), uninitialised. Its base is a capsule that gives the block back
// when it dies: after the array and every view of it (a view's base chain, a memoryview's
// export, an array borrowed from its buffer all hold the array or the capsule). MemoryError
// when the system has no memory for it.
nb::object pooled_output(const std::vector<Py_ssize_t>& shape) {
  if (shape.empty() || shape.size() > NPY_MAXDIMS) {
    // NPY_MAXDIMS is numpy's build's (64 since numpy 2; the message said 32).
    throw std::invalid_argument("_core.kin.output: 1 to " + std::to_string(NPY_MAXDIMS) +
                                " dimensions");
  }
  npy_intp dims[NPY_MAXDIMS];
  std::size_t count = 1;
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (shape[i] < 0) throw std::invalid_argument("_core.kin.output: negative dimension");
    const auto d = static_cast<std::size_t>(shape[i]);
    if (d != 0 && count > std::numeric_limits<std::size_t>::max() / 8 / d) throw std::bad_alloc();
    count *= d;
    dims[i] = static_cast<npy_intp>(shape[i]);
  }
  auto* block = new cukekin::OutputBlock(cukekin::take_output(count * sizeof(double)));
  if (block->data == nullptr) {
    delete block;
    throw std::bad_alloc();  // nanobind raises MemoryError; the Python layer words it
  }
  nb::capsule owner;
  try {
    owner = nb::capsule(block, [](void* p) noexcept {
      auto* held = static_cast<cukekin::OutputBlock*>(p);
      PyTraceMalloc_Untrack(kNumpyTraceDomain, reinterpret_cast<std::uintptr_t>(held->data));
      cukekin::give_back_output(*held);
      delete held;
    });
  } catch (...) {
    cukekin::give_back_output(*block);
    delete block;
    throw;
  }
  // Shown to tracemalloc as numpy shows its own data (its domain, the bytes the array
  // holds): without it a pooled output was invisible there, and a peak over an output's
  // bytes (benchmarks/bench_kinematics.py) read 0. A no-op while tracemalloc is off.
  PyTraceMalloc_Track(kNumpyTraceDomain, reinterpret_cast<std::uintptr_t>(block->data),
                      count * sizeof(double));
  PyObject* array = PyArray_New(&PyArray_Type, static_cast<int>(shape.size()), dims, NPY_DOUBLE,
                                nullptr, block->data, 0, NPY_ARRAY_CARRAY, nullptr);
  if (array == nullptr) throw nb::python_error();  // the capsule gives the block back
  if (PyArray_SetBaseObject(reinterpret_cast<PyArrayObject*>(array), owner.release().ptr()) < 0) {
    Py_DECREF(array);  // SetBaseObject took the capsule even so
    throw nb::python_error();
  }
  return nb::steal(array);
}

// bind_kin's body, in this file's anonymous namespace: its helpers are found before the
// kernels' names of namespace cukekin (via_plan, single...), as at global scope.
void bind(nb::module_& m) {
  if (_import_array() < 0) throw nb::python_error();
  m.doc() = "Compiled forward kinematics, Jacobians and cycloidal trajectories of cukekin.";
  m.attr("SINCOS_VECTOR_BOUND") = cukekin::kSinCosVectorBound;
  m.attr("STREAM_BYTES") = cukekin::kStreamBytes;
  m.def(
      "streams_into",
      [](cb::Out<double, -1> out) { return cukekin::stream_into(out.data(), out.size()); },
      "out"_a,
      "Whether a batch kernel writes out with streaming stores: at least STREAM_BYTES, and "
      "memory written before (a fresh array takes ordinary stores; common/stream.hpp).");

  m.def("output", &pooled_output, "shape"_a,
        nb::sig("def output(shape: collections.abc.Sequence[int]) -> "
                "NDArray[numpy.float64]"),
        "An uninitialised C-contiguous float64 array of shape on the output pool's memory "
        "(mapped 2 MB aligned, huge-page eligible; given back to the pool when its last view "
        "dies). MemoryError when the system has no memory for it.");
  m.def(
      "output_pool",
      [] {
        const cukekin::OutputPoolState s = cukekin::output_pool_state();
        return std::make_tuple(s.entries, s.bytes, s.cap);
      },
      "The output pool's kept blocks, their bytes and its cap [bytes] "
      "(CUKEKIN_OUTPUT_CACHE_MB, read at each call).");
  m.attr("OUTPUT_POOL_ENTRIES") = cukekin::kOutputPoolEntries;
  m.attr("OUTPUT_ALIGN") = cukekin::kOutputAlign;

  nb::class_<Cucumber>(m, "CucumberKernel",
                       "The cucumber arm's closed-form FK and Jacobian (lengths l1..l4 [m]).")
      .def(
          "__init__",
          [](Cucumber* self, double l1, double l2, double l3, double l4) {
            new (self) Cucumber{CucumberGeometry{l1, l2, l3, l4}};
          },
          "l1"_a, "l2"_a, "l3"_a, "l4"_a)
      .def(
          "fk",
          [](const Cucumber& self, const Rows& q, Out3 out) {
            check_out(out, 4, 4);
            return batch(self.fk_kernel(), q, 4, out.data(), 16, out.shape(0));
          },
          "q"_a, "out"_a, "Transforms of q (rows, 4) [rad] into out (rows, 4, 4); the first non-finite row of q, or -1.")
      .def(
          "position",
          [](const Cucumber& self, const Rows& q, Out2 out) {
            if (out.shape(1) != 3) throw std::invalid_argument("_core.kin: out must be (rows, 3)");
            return batch(self.position_kernel(), q, 4, out.data(), 3, out.shape(0));
          },
          "q"_a, "out"_a, "Tool positions of q (rows, 4) [rad] into out (rows, 3) [m]; the first non-finite row, or -1.")
      .def(
          "jacobian",
          [](const Cucumber& self, const Rows& q, Out3 out) {
            check_out(out, 6, 4);
            return batch(self.jacobian_kernel(), q, 4, out.data(), 24, out.shape(0));
          },
          "q"_a, "out"_a, "Jacobians of q (rows, 4) [rad] into out (rows, 6, 4); the first non-finite row, or -1.")
      .def(
          "fk1",
          [](const Cucumber& self, nb::handle q) { return single(self.fk_kernel(), q, 4, 2, 4, 4); },
          "q"_a.none(), nb::sig("def fk1(self, q: object | None) -> NDArray[numpy.float64] | None"), "One transform (4, 4) of a plain q; None if q is not plain or not finite.")
      .def(
          "position1",
          [](const Cucumber& self, nb::handle q) {
            return single(self.position_kernel(), q, 4, 1, 3, 0);
          },
          "q"_a.none(), nb::sig("def position1(self, q: object | None) -> NDArray[numpy.float64] | None"), "One tool position (3,) [m] of a plain q, else None.")
      .def(
          "jacobian1",
          [](const Cucumber& self, nb::handle q) {
            return single(self.jacobian_kernel(), q, 4, 2, 6, 4);
          },
          "q"_a.none(), nb::sig("def jacobian1(self, q: object | None) -> NDArray[numpy.float64] | None"), "One Jacobian (6, 4) of a plain q, else None.");

  nb::class_<DH>(m, "DHKernel", "FK and Jacobian of a revolute D-H chain, standard or modified.")
      .def(
          "__init__",
          [](DH* self, bool modified, std::vector<double> a, std::vector<double> d,
             std::vector<double> cos_alpha, std::vector<double> sin_alpha,
             std::vector<double> cos_theta, std::vector<double> sin_theta, const Mat& base,
             const Mat& tool) {
            const std::size_t n = a.size();
            for (const auto* v : {&d, &cos_alpha, &sin_alpha, &cos_theta, &sin_theta}) {
              if (v->size() != n) throw std::invalid_argument("_core.kin: one value per joint");
            }
            if (n == 0) throw std::invalid_argument("_core.kin: a chain needs a joint");
            new (self) DH{};
            self->chain.modified = modified;
            self->chain.a = std::move(a);
            self->chain.d = std::move(d);
            self->chain.cos_alpha = std::move(cos_alpha);
            self->chain.sin_alpha = std::move(sin_alpha);
            self->chain.cos_theta = std::move(cos_theta);
            self->chain.sin_theta = std::move(sin_theta);
            copy_rows3x4(base, self->chain.base, "base");
            copy_rows3x4(tool, self->chain.tool, "tool");
          },
          "modified"_a, "a"_a, "d"_a, "cos_alpha"_a, "sin_alpha"_a, "cos_theta"_a, "sin_theta"_a,
          "base"_a, "tool"_a)
      .def_prop_ro("n", [](const DH& self) { return self.chain.n(); })
      .def(
          "fk",
          [](const DH& self, const Rows& q, Out3 out) {
            check_out(out, 4, 4);
            return batch(self.fk_kernel(), q, self.chain.n(), out.data(), 16, out.shape(0));
          },
          "q"_a, "out"_a, "Transforms of q (rows, n) [rad] into out (rows, 4, 4); the first non-finite row, or -1.")
      .def(
          "jacobian",
          [](const DH& self, const Rows& q, Out3 out) {
            const std::size_t n = self.chain.n();
            check_out(out, 6, n);
            return batch(self.jacobian_kernel(), q, n, out.data(), 6 * n, out.shape(0));
          },
          "q"_a, "out"_a, "Jacobians of q (rows, n) [rad] into out (rows, 6, n); the first non-finite row, or -1.")
      .def(
          "fk1",
          [](const DH& self, nb::handle q) {
            return single(self.fk_kernel(), q, self.chain.n(), 2, 4, 4);
          },
          "q"_a.none(), nb::sig("def fk1(self, q: object | None) -> NDArray[numpy.float64] | None"), "One transform (4, 4) of a plain q (n,); None if not plain or not finite.")
      .def(
          "jacobian1",
          [](const DH& self, nb::handle q) {
            const std::size_t n = self.chain.n();
            return single(self.jacobian_kernel(), q, n, 2, 6, static_cast<npy_intp>(n));
          },
          "q"_a.none(), nb::sig("def jacobian1(self, q: object | None) -> NDArray[numpy.float64] | None"), "One Jacobian (6, n) of a plain q (n,), else None.");

  m.def("cycloid", &cycloid<double>, "t"_a, "t0"_a, "duration"_a, "q0"_a, "step"_a, "qf"_a,
        "rate"_a, "accel"_a, "q"_a, "dq"_a, "ddq"_a,
        "Cycloidal samples of B moves x J joints at N times into (B, J, N) outputs.");
  m.def("cycloid", &cycloid<float>, "t"_a, "t0"_a, "duration"_a, "q0"_a, "step"_a, "qf"_a,
        "rate"_a, "accel"_a, "q"_a, "dq"_a, "ddq"_a);
}

}  // namespace

void cukekin::bindings::bind_kin(nb::module_& m) { bind(m); }

// cukekin._core.ik: the cucumber arm's closed-form IK (src/core/ik/closed_form.hpp).
//
// Thin: the Python front (cukekin/ik/_closed_form.py) validates, broadcasts and
// allocates; these functions check only what would otherwise corrupt memory.
#include <nanobind/nanobind.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <structmember.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <tuple>

#include "bindings/interrupt.hpp"
#include "bindings/modules.hpp"
#include "bindings/ndarray.hpp"
#include "bindings/plain.hpp"
#include "common/parallel.hpp"
#include "common/vecmath.hpp"
#include "ik/closed_form.hpp"

namespace nb = nanobind;
using namespace nb::literals;
namespace ik = cukekin::ik;

namespace {

namespace cb = cukekin::bindings;
using cb::require;
using Targets = cb::In<double, 2>;   // (n, 3)
using Values = cb::In<double, 1>;    // (n,)
using Near = cb::In<double, 2>;      // (n, 4)
using TargetOut = cb::Out<double, 2>;
using QOut = cb::Out<double, 2>;
using QAllOut = cb::Out<double, 3>;
using StatusOut = cb::Out<std::int8_t, 1>;
using StatusAllOut = cb::Out<std::int8_t, 2>;
using VOut = cb::Out<double, 1>;

ik::Geometry geometry(double l1, double l2, double l3, double l4, const std::array<double, 4>& lower,
                      const std::array<double, 4>& upper) {
  ik::Geometry g{l1, l2, l3, l4, {}, {}};
  for (int j = 0; j < 4; ++j) {
    g.lower[j] = lower[j];
    g.upper[j] = upper[j];
  }
  return g;
}

// The pitch and q_near operands of a batch of n rows: one value for all, or one per row.
ik::Rows rows(const Targets& target, const Values& pitch, const std::optional<Near>& q_near) {
  const std::size_t n = target.shape(0);
  require(target.shape(1) == 3, "target: (n, 3)");
  if (pitch.shape(0) != 1 && pitch.shape(0) != n) throw std::invalid_argument("pitch: 1 or n values");
  ik::Rows r{target.data(), pitch.data(), pitch.shape(0) == 1 ? 0u : 1u, nullptr, 0, nullptr, nullptr};
  if (q_near) {
    if ((q_near->shape(0) != 1 && q_near->shape(0) != n) || q_near->shape(1) != 4)
      throw std::invalid_argument("q_near: 1 or n rows of 4");
    r.q_near = q_near->data();
    r.near_stride = q_near->shape(0) == 1 ? 0 : 4;
  }
  return r;
}

// The one-target entry: a builtin function point(target, pitch) (CPython's METH_FASTCALL,
// no nanobind dispatch) that solves a target given plainly and returns the result object
// itself, made here: an instance of `cls` (cukekin's CucumberIKSolution) allocated by its
// type's tp_alloc, its slots written as cukekin.model._ik_solution._fill writes them
// (_code: the status; _target and _q: tuples of floats, the values solved and the batch's
// row bits; _status and _residual: None; _pitch: the float pitch; _fk_position), or None
// for any other target or pitch (the Python front then validates them).
constexpr const char* kSlotNames[7] = {"_code",   "_target",       "_q",       "_status",
                                       "_pitch",  "_fk_position",  "_residual"};
enum Slot { kCode, kTarget, kQ, kStatus, kPitch, kFk, kResidual };

struct Point {
  const ik::Solver* solver;  // the Solver object below owns it
  nb::object owner;          // that Solver, kept alive
  nb::object cls, fk;        // the result type and the arm's FK (its residual)
  Py_ssize_t offset[7];      // of each slot in an instance of cls
};

// Where an instance of cls keeps the slot `name`: a writable object member that cls has
// (a __slots__ entry of it or of a base), else invalid_argument.
Py_ssize_t slot_offset(PyTypeObject* cls, const char* name) {
  // A member descriptor read from its class is the descriptor itself.
  const nb::object descr = nb::steal(PyObject_GetAttrString(reinterpret_cast<PyObject*>(cls), name));
  if (!descr.is_valid()) PyErr_Clear();
  if (!descr.is_valid() || Py_TYPE(descr.ptr()) != &PyMemberDescr_Type ||
      !PyType_IsSubtype(cls, PyDescr_TYPE(descr.ptr())))
    throw std::invalid_argument(std::string("point_function: cls has no slot ") + name);
  const PyMemberDef* def = reinterpret_cast<PyMemberDescrObject*>(descr.ptr())->d_member;
  if (def->type != T_OBJECT_EX || (def->flags & READONLY) != 0)
    throw std::invalid_argument(std::string("point_function: ") + name + " is not a writable object slot");
  return def->offset;
}

PyObject* point_call(PyObject* self, PyObject* const* args, Py_ssize_t nargs) noexcept {
  if (nargs != 2) {
    PyErr_SetString(PyExc_TypeError, "point(target, pitch) takes 2 arguments");
    return nullptr;
  }
  const Point& st = *nb::inst_ptr<Point>(self);
  PyObject* pitch_obj = args[1];
  double pitch;
  if (PyFloat_CheckExact(pitch_obj)) {
    pitch = PyFloat_AS_DOUBLE(pitch_obj);
    Py_INCREF(pitch_obj);
  } else if (PyLong_CheckExact(pitch_obj)) {  // an int pitch, exactly a float: as float(pitch)
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(pitch_obj, &overflow);
    constexpr long long kExact = 1LL << 53;
    if (overflow != 0 || v < -kExact || v > kExact) Py_RETURN_NONE;
    pitch = static_cast<double>(v);
    pitch_obj = PyFloat_FromDouble(pitch);
    if (pitch_obj == nullptr) return nullptr;
  } else {
    Py_RETURN_NONE;
  }
  double scratch[3];
  const double* given = std::isfinite(pitch) ? cb::plain_row(args[0], 3, scratch, true) : nullptr;
  if (given == nullptr) {
    Py_DECREF(pitch_obj);
    Py_RETURN_NONE;
  }
  const double p[3] = {given[0], given[1], given[2]};  // read once: the values solved
  double q[4];
  std::int8_t status;
  const ik::Rows r{p, &pitch, 0, nullptr, 0, q, &status};
  ik::solve_range(*st.solver, ik::Mode::first_valid, r, 0, 1);
  PyObject* code = PyLong_FromLong(status);
  PyObject* target = PyTuple_New(3);
  PyObject* angles = PyTuple_New(4);
  bool ok = code != nullptr && target != nullptr && angles != nullptr;
  for (int k = 0; ok && k < 3; ++k) {
    PyObject* v = PyFloat_FromDouble(p[k]);
    ok = v != nullptr;
    if (ok) PyTuple_SET_ITEM(target, k, v);
  }
  for (int k = 0; ok && k < 4; ++k) {
    PyObject* v = PyFloat_FromDouble(q[k]);
    ok = v != nullptr;
    if (ok) PyTuple_SET_ITEM(angles, k, v);
  }
  auto* type = reinterpret_cast<PyTypeObject*>(st.cls.ptr());
  PyObject* out = ok ? type->tp_alloc(type, 0) : nullptr;
  if (out == nullptr) {
    Py_XDECREF(code);
    Py_XDECREF(target);
    Py_XDECREF(angles);
    Py_DECREF(pitch_obj);
    return nullptr;
  }
  // A new instance's slots are NULL: each takes the reference made above (as a slot's
  // assignment would, without its descriptor lookup).
  char* base = reinterpret_cast<char*>(out);
  const auto put = [&](Slot slot, PyObject* v) {
    *reinterpret_cast<PyObject**>(base + st.offset[slot]) = v;
  };
  put(kCode, code);
  put(kTarget, target);
  put(kQ, angles);
  put(kStatus, Py_NewRef(Py_None));
  put(kPitch, pitch_obj);
  put(kFk, Py_NewRef(st.fk.ptr()));
  put(kResidual, Py_NewRef(Py_None));
  return out;
}

PyMethodDef kPointDef = {
    "point", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&point_call)), METH_FASTCALL,
    "point(target, pitch)\n--\n\n"
    "The solution of one target given plainly (3 floats in a list or tuple, or a float64\n"
    "array of shape (3,)) with a finite float pitch (or an int that a float holds exactly),\n"
    "made in one call; None for any other target or pitch."};

// Rows beyond which a plain batch is handed to ik::solve with the GIL released (threads,
// Ctrl-C polled); below, the calling thread solves it holding the GIL, as ik::solve would
// on one thread without a poll.
constexpr std::size_t kPlainBatchOnThread = 16384;
constexpr npy_intp kMaxElements = npy_intp{1} << 32;  // cukekin._validate.MAX_ELEMENTS

PyArrayObject* as_array(const nb::object& o) { return reinterpret_cast<PyArrayObject*>(o.ptr()); }

// A new read-only C-contiguous array of `ndim` dimensions (`dims`) whose memory is a new bytes
// object (its base), or python_error; the kernel fills it through PyArray_DATA before anyone
// sees it (a bytes object made empty may be written until it is shared). Sealed: numpy lets
// an array be made writable again only if it owns its data or its base is writable, and an
// ndarray owner (cukekin._validate.frozen's) is reached by `.base` and made writable again,
// while bytes never are (cukekin.model._ik_solution._is_sealed).
nb::object sealed_array(int ndim, npy_intp* dims, int type) {
  PyArray_Descr* descr = PyArray_DescrFromType(type);
  if (descr == nullptr) throw nb::python_error();
  npy_intp bytes = PyDataType_ELSIZE(descr);
  for (int k = 0; k < ndim; ++k) bytes *= dims[k];
  const nb::object owner = nb::steal(PyBytes_FromStringAndSize(nullptr, bytes));
  if (!owner.is_valid()) {
    Py_DECREF(descr);
    throw nb::python_error();
  }
  // Steals descr; flags 0: read-only, C order (no strides given).
  PyObject* a = PyArray_NewFromDescr(&PyArray_Type, descr, ndim, dims, nullptr,
                                     PyBytes_AS_STRING(owner.ptr()), 0, nullptr);
  if (a == nullptr) throw nb::python_error();
  const nb::object array = nb::steal(a);
  if (PyArray_SetBaseObject(as_array(array), owner.inc_ref().ptr()) != 0) throw nb::python_error();
  return array;
}

// A batch given plainly: an exact, aligned, native, C-contiguous float64 ndarray of shape
// (..., 3) with at least one leading axis and one row, and a finite float pitch, solved in
// one call into new arrays: (target, q, status) of shapes (..., 3), (..., 4), (...), each
// sealed (sealed_array); None for anything else (the Python front then validates it).
nb::object plain_batch(const ik::Solver& s, PyObject* target_obj, PyObject* pitch_obj) {
  if (!PyFloat_CheckExact(pitch_obj) || !std::isfinite(PyFloat_AS_DOUBLE(pitch_obj)) ||
      !PyArray_CheckExact(target_obj))
    return nb::none();
  auto* t = reinterpret_cast<PyArrayObject*>(target_obj);
  const int ndim = PyArray_NDIM(t);
  if (PyArray_TYPE(t) != NPY_DOUBLE || ndim < 2 || PyArray_DIM(t, ndim - 1) != 3 ||
      !PyArray_IS_C_CONTIGUOUS(t) || !PyArray_ISALIGNED(t) || !PyArray_ISNOTSWAPPED(t))
    return nb::none();
  const npy_intp size = PyArray_SIZE(t);
  // The angles' cap (4 per 3 target numbers): beyond it the Python front refuses the batch.
  if (size == 0 || size / 3 * 4 > kMaxElements) return nb::none();
  const auto n = static_cast<std::size_t>(size / 3);
  npy_intp dims[NPY_MAXDIMS];
  std::copy(PyArray_DIMS(t), PyArray_DIMS(t) + ndim, dims);
  const nb::object copy = sealed_array(ndim, dims, NPY_DOUBLE);
  dims[ndim - 1] = 4;
  const nb::object q = sealed_array(ndim, dims, NPY_DOUBLE);
  const nb::object status = sealed_array(ndim - 1, dims, NPY_INT8);
  const double pitch = PyFloat_AS_DOUBLE(pitch_obj);
  const ik::Rows r{static_cast<const double*>(PyArray_DATA(t)),
                   &pitch,
                   0,
                   nullptr,
                   0,
                   static_cast<double*>(PyArray_DATA(as_array(q))),
                   static_cast<std::int8_t*>(PyArray_DATA(as_array(status))),
                   static_cast<double*>(PyArray_DATA(as_array(copy)))};
  if (n <= kPlainBatchOnThread) {
    ik::solve_range(s, ik::Mode::first_valid, r, 0, n);
  } else {
    cukekin::bindings::Interrupt interrupt;  // Ctrl-C stops a big batch
    {
      cukekin::bindings::Released release;
      ik::solve(s, ik::Mode::first_valid, r, n, &interrupt);
    }
    interrupt.raise_if_stopped();
  }
  return nb::make_tuple(copy, q, status);
}

// bind_ik's body, in this file's anonymous namespace: its helpers are found before the
// kernels' names of namespace cukekin (via_plan, single...), as at global scope.
void bind(nb::module_& m) {
  m.doc() = "The cucumber arm's closed-form IK: the compiled kernel behind cukekin.CucumberArm.ik.";
  if (_import_array() < 0) throw nb::python_error();
  // The status codes of every solver (common/status.hpp), as STATUS_<NAME>: cukekin.IKStatus
  // reads them.
  for (int code = 0; code < cukekin::kStatusCount; ++code)
    m.attr((std::string("STATUS_") + cukekin::kStatusNames[code]).c_str()) = code;
  m.attr("LIMIT_TOLERANCE") = ik::kLimitTolerance;
  m.attr("LIMIT_TOLERANCE_MAX") = ik::kLimitToleranceMax;
  m.attr("REACH_TOLERANCE") = ik::kReachTolerance;

  nb::class_<Point>(m, "PointState",
                    "What a Solver's point function holds: the Solver, the result class, its FK.");

  nb::class_<ik::Solver>(m, "Solver", "Closed-form IK of one geometry (lengths [m], limits [rad]).")
      .def(
          "__init__",
          [](ik::Solver* self, double l1, double l2, double l3, double l4, const std::array<double, 4>& lower,
             const std::array<double, 4>& upper) {
            new (self) ik::Solver(geometry(l1, l2, l3, l4, lower, upper));
          },
          "l1"_a, "l2"_a, "l3"_a, "l4"_a, "lower"_a, "upper"_a)
      .def(
          "solve",
          [](const ik::Solver& s, const Targets& target, const Values& pitch, const std::optional<Near>& q_near,
             QOut& q, StatusOut& status, std::optional<TargetOut>& target_copy) {
            const std::size_t n = target.shape(0);
            require(q.shape(0) == n && q.shape(1) == 4 && status.shape(0) == n, "q (n, 4), status (n,)");
            ik::Rows r = rows(target, pitch, q_near);
            r.q = q.data();
            r.status = status.data();
            if (target_copy) {
              require(target_copy->shape(0) == n && target_copy->shape(1) == 3, "target_copy: (n, 3)");
              r.target_copy = target_copy->data();
            }
            cukekin::bindings::Interrupt interrupt;  // Ctrl-C stops a big batch
            {
              cukekin::bindings::Released release;
              ik::solve(s, q_near ? ik::Mode::nearest : ik::Mode::first_valid, r, n, &interrupt);
            }
            interrupt.raise_if_stopped();
          },
          "target"_a, "pitch"_a, "q_near"_a.none(), "q"_a, "status"_a, "target_copy"_a.none(),
          "Solve rows of target (n, 3) [m] into q (n, 4) [rad] and status (n,); pitch and q_near\n"
          "hold one row for all or one per row; with q_near the nearest valid branch is chosen.\n"
          "target_copy (n, 3), if given, receives a copy of target in the same pass.")
      .def(
          "solve_all",
          [](const ik::Solver& s, const Targets& target, const Values& pitch, QAllOut& q, StatusAllOut& status) {
            const std::size_t n = target.shape(0);
            require(q.shape(0) == n && q.shape(1) == 4 && q.shape(2) == 4 && status.shape(0) == n &&
                        status.shape(1) == 4,
                    "q (n, 4, 4), status (n, 4)");
            ik::Rows r = rows(target, pitch, std::nullopt);
            r.q = q.data();
            r.status = status.data();
            cukekin::bindings::Interrupt interrupt;  // Ctrl-C stops a big batch
            {
              cukekin::bindings::Released release;
              ik::solve(s, ik::Mode::all, r, n, &interrupt);
            }
            interrupt.raise_if_stopped();
          },
          "target"_a, "pitch"_a, "q"_a, "status"_a,
          "Every branch: q (n, 4, 4) [rad] (branch, joint) and status (n, 4).")
      .def(
          "point_function",
          [](const ik::Solver& s, nb::handle cls, nb::object fk) -> nb::object {
            if (!PyType_Check(cls.ptr())) throw std::invalid_argument("point_function: cls is a class");
            auto* type = reinterpret_cast<PyTypeObject*>(cls.ptr());
            Point point{&s, nb::find(&s), nb::borrow(cls), std::move(fk), {}};
            if (!point.owner.is_valid()) throw std::invalid_argument("point_function: no Solver object");
            for (int k = 0; k < 7; ++k) point.offset[k] = slot_offset(type, kSlotNames[k]);
            nb::object state = nb::cast(std::move(point));
            PyObject* f = PyCFunction_New(&kPointDef, state.ptr());
            if (f == nullptr) throw nb::python_error();
            return nb::steal(f);
          },
          "cls"_a, "fk_position"_a.none(),
          nb::sig("def point_function(self, cls: type, fk_position: object) -> "
                  "collections.abc.Callable[[object, object], object | None]"),
          "The one-target entry: point(target, pitch), a builtin function that returns a new\n"
          "instance of cls (an IKSolution class: its slots set as _fill sets them, fk_position\n"
          "its residual's FK) for a target given plainly and a finite float (or exact int)\n"
          "pitch, the batch's row bits; None for any other target or pitch.")
      .def(
          "solve_plain",
          [](const ik::Solver& s, nb::handle target, nb::handle pitch) -> nb::object {
            return plain_batch(s, target.ptr(), pitch.ptr());
          },
          "target"_a.none(), "pitch"_a.none(),
          nb::sig("def solve_plain(self, target: object | None, pitch: object | None) -> "
                  "tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], "
                  "numpy.typing.NDArray[numpy.int8]] | None"),
          "A batch given plainly (a C-contiguous float64 array of shape (..., 3), one row or\n"
          "more) and a finite float pitch, in one call: (target, q, status), new read-only\n"
          "arrays of shapes (..., 3) [m], (..., 4) [rad] and (...), the rows of solve; None for\n"
          "any other target or pitch.");

  m.def(
      "atan2",
      [](const Values& y, const Values& x, VOut& out) {
        const std::size_t n = y.shape(0);
        if (x.shape(0) != n || out.shape(0) != n) throw std::invalid_argument("y, x, out: n values");
        const double* py = y.data();
        const double* px = x.data();
        double* po = out.data();
        cukekin::bindings::Released release;
        for (std::size_t i = 0; i < n; ++i) po[i] = cukekin::vm::atan2(py[i], px[i]);
      },
      "y"_a, "x"_a, "out"_a, "The kernel's polynomial atan2 [rad], for its accuracy test.");
  m.def("worker_count", &cukekin::worker_count, "Threads a batch is split over.");
  m.def(
      "parallel_rows",
      [](VOut& out, std::int64_t fail_row) {
        const std::size_t n = out.shape(0);
        double* po = out.data();
        cukekin::bindings::Released release;
        cukekin::parallel_for(n, 1, [po, fail_row](std::size_t lo, std::size_t hi) {
          for (std::size_t i = lo; i < hi; ++i) {
            if (static_cast<std::int64_t>(i) == fail_row) {
              throw std::runtime_error("row " + std::to_string(i) + " failed");
            }
            po[i] = static_cast<double>(i);
          }
        });
      },
      "out"_a, "fail_row"_a,
      "Writes each row's index into out over worker_count() threads, row fail_row throwing "
      "(the test of parallel_for's exception path).");
}

}  // namespace

void cukekin::bindings::bind_ik(nb::module_& m) { bind(m); }

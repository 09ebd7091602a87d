// cukekin._ik_core: the cucumber arm's closed-form IK (src/core/ik/closed_form.hpp).
//
// Thin: the Python front (cukekin/ik/_closed_form.py) validates, broadcasts and
// allocates; these functions check only what would otherwise corrupt memory.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <structmember.h>

#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <tuple>

#include "bindings/plain.hpp"
#include "bindings/simd.hpp"
#include "common/parallel.hpp"
#include "common/vecmath.hpp"
#include "ik/closed_form.hpp"

namespace nb = nanobind;
using namespace nb::literals;
namespace ik = cukekin::ik;

namespace {

using Targets = nb::ndarray<const double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using Values = nb::ndarray<const double, nb::shape<-1>, nb::c_contig, nb::device::cpu>;
using Near = nb::ndarray<const double, nb::shape<-1, 4>, nb::c_contig, nb::device::cpu>;
using TargetOut = nb::ndarray<double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using QOut = nb::ndarray<double, nb::shape<-1, 4>, nb::c_contig, nb::device::cpu>;
using QAllOut = nb::ndarray<double, nb::shape<-1, 4, 4>, nb::c_contig, nb::device::cpu>;
using StatusOut = nb::ndarray<std::int8_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>;
using StatusAllOut = nb::ndarray<std::int8_t, nb::shape<-1, 4>, nb::c_contig, nb::device::cpu>;
using VOut = nb::ndarray<double, nb::shape<-1>, nb::c_contig, nb::device::cpu>;
using One = std::tuple<double, double, double, double, int>;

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
  if (pitch.shape(0) != 1 && pitch.shape(0) != n) throw std::invalid_argument("pitch: 1 or n values");
  ik::Rows r{target.data(), pitch.data(), pitch.shape(0) == 1 ? 0u : 1u, nullptr, 0, nullptr, nullptr};
  if (q_near) {
    if (q_near->shape(0) != 1 && q_near->shape(0) != n) throw std::invalid_argument("q_near: 1 or n rows");
    r.q_near = q_near->data();
    r.near_stride = q_near->shape(0) == 1 ? 0 : 4;
  }
  return r;
}

One solve_one(const ik::Solver& s, ik::Mode mode, double x, double y, double z, double pitch,
              const double* near) {
  const double target[3] = {x, y, z};
  double q[4];
  std::int8_t status;
  const ik::Rows r{target, &pitch, 0, near, 0, q, &status};
  ik::solve_range(s, mode, r, 0, 1);
  return {q[0], q[1], q[2], q[3], status};
}

// cukekin.IKSolution, whose single-target form solve_point builds here: a new instance
// of the type with its slots filled (the form IKSolution.__init__ makes of a status int,
// two tuples and a float pitch), without running Python code. set_solution_type checks
// that the type is a slotted class on object with exactly these object slots and
// records where each lives in the instance (its member descriptor's offset).
constexpr const char* kSlots[] = {"_code", "_fk_position", "_pitch", "_q", "_residual", "_status", "_target"};
constexpr int kSlotCount = 7;
PyTypeObject* solution_type = nullptr;
Py_ssize_t slot_offset[kSlotCount] = {};

void set_solution_type(nb::handle type) {
  if (!PyType_Check(type.ptr())) throw nb::type_error("solution type: expected a class");
  auto* t = reinterpret_cast<PyTypeObject*>(type.ptr());
  if (t->tp_dictoffset != 0 || t->tp_base != &PyBaseObject_Type || t->tp_alloc != PyType_GenericAlloc ||
      nb::len(nb::object(nb::borrow(type).attr("__slots__"))) != kSlotCount)
    throw nb::type_error("solution type: expected a class on object with __slots__ and no __dict__");
  Py_ssize_t offsets[kSlotCount];
  for (int k = 0; k < kSlotCount; ++k) {
    PyObject* descriptor = PyDict_GetItemString(t->tp_dict, kSlots[k]);  // borrowed
    if (descriptor == nullptr || Py_TYPE(descriptor) != &PyMemberDescr_Type)
      throw nb::type_error((std::string("solution type: no slot ") + kSlots[k]).c_str());
    const PyMemberDef* member = reinterpret_cast<PyMemberDescrObject*>(descriptor)->d_member;
    if (member->type != T_OBJECT_EX || member->offset <= 0 ||
        member->offset + static_cast<Py_ssize_t>(sizeof(PyObject*)) > t->tp_basicsize)
      throw nb::type_error((std::string("solution type: slot ") + kSlots[k] + " is not an object slot").c_str());
    offsets[k] = member->offset;
  }
  Py_INCREF(t);
  if (solution_type != nullptr) Py_DECREF(solution_type);
  solution_type = t;
  std::copy(offsets, offsets + kSlotCount, slot_offset);
}

nb::object point_solution(const double* p, const One& one, nb::handle pitch, nb::handle fk_position) {
  if (solution_type == nullptr) throw std::runtime_error("set_solution_type was not called");
  nb::object values[kSlotCount] = {
      nb::steal(PyLong_FromLong(std::get<4>(one))),
      nb::borrow(fk_position),
      nb::borrow(pitch),
      nb::make_tuple(std::get<0>(one), std::get<1>(one), std::get<2>(one), std::get<3>(one)),
      nb::none(),
      nb::none(),
      nb::make_tuple(p[0], p[1], p[2])};
  if (!values[0].is_valid()) throw nb::python_error();
  PyObject* out = solution_type->tp_alloc(solution_type, 0);  // slots zeroed (unset)
  if (out == nullptr) throw nb::python_error();
  char* base = reinterpret_cast<char*>(out);
  for (int k = 0; k < kSlotCount; ++k)
    *reinterpret_cast<PyObject**>(base + slot_offset[k]) = values[k].release().ptr();
  return nb::steal(out);
}

}  // namespace

NB_MODULE(_ik_core, m) {
  m.doc() = "The cucumber arm's closed-form IK: the compiled kernel behind cukekin.CucumberArm.ik.";
  // Solvers held by module-level objects (an arm in a global) live until the
  // interpreter's last moments, after nanobind's leak check: not leaks.
  nb::set_leak_warnings(false);
  if (_import_array() < 0) throw nb::python_error();
  cukekin::bindings::add_simd(m);
  // The status codes of every solver (common/status.hpp), as STATUS_<NAME>: cukekin.IKStatus
  // reads them.
  for (int code = 0; code < cukekin::kStatusCount; ++code)
    m.attr((std::string("STATUS_") + cukekin::kStatusNames[code]).c_str()) = code;
  m.attr("LIMIT_TOLERANCE") = ik::kLimitTolerance;
  m.attr("LIMIT_TOLERANCE_MAX") = ik::kLimitToleranceMax;
  m.attr("REACH_TOLERANCE") = ik::kReachTolerance;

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
            if (q.shape(0) != n || status.shape(0) != n) throw std::invalid_argument("q, status: n rows");
            ik::Rows r = rows(target, pitch, q_near);
            r.q = q.data();
            r.status = status.data();
            if (target_copy) {
              if (target_copy->shape(0) != n) throw std::invalid_argument("target_copy: n rows");
              r.target_copy = target_copy->data();
            }
            nb::gil_scoped_release release;
            ik::solve(s, q_near ? ik::Mode::nearest : ik::Mode::first_valid, r, n);
          },
          "target"_a, "pitch"_a, "q_near"_a.none(), "q"_a, "status"_a, "target_copy"_a.none(),
          "Solve rows of target (n, 3) [m] into q (n, 4) [rad] and status (n,); pitch and q_near\n"
          "hold one row for all or one per row; with q_near the nearest valid branch is chosen.\n"
          "target_copy (n, 3), if given, receives a copy of target in the same pass.")
      .def(
          "solve_all",
          [](const ik::Solver& s, const Targets& target, const Values& pitch, QAllOut& q, StatusAllOut& status) {
            const std::size_t n = target.shape(0);
            if (q.shape(0) != n || status.shape(0) != n) throw std::invalid_argument("q, status: n rows");
            ik::Rows r = rows(target, pitch, std::nullopt);
            r.q = q.data();
            r.status = status.data();
            nb::gil_scoped_release release;
            ik::solve(s, ik::Mode::all, r, n);
          },
          "target"_a, "pitch"_a, "q"_a, "status"_a,
          "Every branch: q (n, 4, 4) [rad] (branch, joint) and status (n, 4).")
      .def(
          "solve_one",
          [](const ik::Solver& s, double x, double y, double z, double pitch) {
            return solve_one(s, ik::Mode::first_valid, x, y, z, pitch, nullptr);
          },
          "x"_a, "y"_a, "z"_a, "pitch"_a, "One target [m]: (q0, q1, q2, q3, status), the batch's row bits.")
      .def(
          "solve_point",
          [](const ik::Solver& s, nb::handle fk_position, nb::handle target, nb::handle pitch) -> nb::object {
            double scratch[3];
            const PyObject* pitch_obj = pitch.ptr();
            if (!PyFloat_CheckExact(pitch_obj) || !std::isfinite(PyFloat_AS_DOUBLE(pitch_obj)))
              return nb::none();
            const double* p = cukekin::bindings::plain_row(target.ptr(), 3, scratch, true);
            if (p == nullptr) return nb::none();
            const double a = PyFloat_AS_DOUBLE(pitch_obj);
            const One one = solve_one(s, ik::Mode::first_valid, p[0], p[1], p[2], a, nullptr);
            return point_solution(p, one, pitch, fk_position);
          },
          "fk_position"_a.none(), "target"_a.none(), "pitch"_a.none(),
          nb::sig("def solve_point(self, fk_position: object | None, target: object | None, "
                  "pitch: object | None) -> object | None"),
          "One target given plainly (3 floats in a list or tuple, or a float64 array of shape\n"
          "(3,)) and a finite float pitch: its IKSolution (the type given to\n"
          "set_solution_type, checked by fk_position), built here; None for any other\n"
          "target or pitch.")
      .def(
          "solve_one_near",
          [](const ik::Solver& s, double x, double y, double z, double pitch, double n0, double n1, double n2,
             double n3) {
            const double near[4] = {n0, n1, n2, n3};
            return solve_one(s, ik::Mode::nearest, x, y, z, pitch, near);
          },
          "x"_a, "y"_a, "z"_a, "pitch"_a, "n0"_a, "n1"_a, "n2"_a, "n3"_a,
          "One target [m], the valid branch nearest (n0, n1, n2, n3) [rad].");

  m.def(
      "atan2",
      [](const Values& y, const Values& x, VOut& out) {
        const std::size_t n = y.shape(0);
        if (x.shape(0) != n || out.shape(0) != n) throw std::invalid_argument("y, x, out: n values");
        const double* py = y.data();
        const double* px = x.data();
        double* po = out.data();
        nb::gil_scoped_release release;
        for (std::size_t i = 0; i < n; ++i) po[i] = cukekin::vm::atan2(py[i], px[i]);
      },
      "y"_a, "x"_a, "out"_a, "The kernel's polynomial atan2 [rad], for its accuracy test.");
  m.def("set_solution_type", &set_solution_type, "type"_a,
        "The IKSolution class whose single-target form solve_point builds.");
  m.def("worker_count", &cukekin::worker_count, "Threads a batch is split over.");
}

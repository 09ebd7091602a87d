// cukekin._core.robot: batched kinematics and numerical IK of any Pinocchio model.
//
// Thin bindings: the Python layer (cukekin.model._pinocchio) validates shapes, dtypes and
// values and turns the exceptions raised here into CukekinErrors. The GIL is released
// around every batch kernel. The single-configuration entry points (fk1, jacobian1) read
// a plain float64 array or a list of floats through numpy's C API (nanobind's ndarray
// goes through __dlpack__: microseconds a call), keep the GIL (one row costs less than
// releasing it) and return None when q is not plain or not finite, so that the caller
// takes its general path, which validates and raises.
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bindings/geometry.hpp"
#include "bindings/interrupt.hpp"
#include "bindings/modules.hpp"
#include "bindings/ndarray.hpp"
#include "bindings/plain.hpp"
#include "pinocchio/arm.hpp"
#include "pinocchio/config.hpp"

namespace nb = nanobind;
using cukekin::bindings::GeometryHandle;
using cukekin::pin::ArmGeometry;
using cukekin::pin::IKOptions;
using cukekin::pin::Robot;

using namespace cukekin::bindings;  // In, Out, require, Interrupt

namespace {

std::size_t checked_frame(const Robot& model, std::size_t frame) {
  require(frame < model.frame_count(), "frame index out of range");
  return frame;
}

// One configuration through the batch kernel (n = 1): bindings/plain.hpp's single, into
// a new float64 array of shape (d0, d1); None when q is not plain or not finite.
template <class Kernel>
nb::object single_frame(const Robot& model, std::size_t frame, nb::handle q, npy_intp d0,
                  npy_intp d1, Kernel kernel) {
  checked_frame(model, frame);
  PyObject* out = cukekin::bindings::single(q.ptr(), static_cast<std::size_t>(model.nq()), 2,
                                            d0, d1, kernel);
  return out == nullptr ? nb::none() : nb::steal(out);
}

// A new numpy array holding a copy of values: (rows, cols), or (rows,) for cols == 0.
template <class T>
nb::ndarray<nb::numpy, T> array_copy(const std::vector<T>& values, std::size_t cols) {
  auto* held = new std::vector<T>(values);
  nb::capsule owner(held, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  if (cols == 0) return nb::ndarray<nb::numpy, T>(held->data(), {held->size()}, owner);
  return nb::ndarray<nb::numpy, T>(held->data(), {held->size() / cols, cols}, owner);
}

// bind_robot's body, in this file's anonymous namespace: its helpers are found before the
// kernels' names of namespace cukekin (via_plan, single...), as at global scope.
void bind(nb::module_& m) {
  if (_import_array() < 0) throw nb::python_error();
  m.doc() = "Batched kinematics and numerical IK of any Pinocchio model (Pinocchio's C++ library).";
  m.attr("PINOCCHIO_VERSION") = PINOCCHIO_VERSION;
  // The numerical IK's defaults: IKOptions' (arm.hpp), the only ones (cukekin.IK_DEFAULTS).
  const IKOptions defaults;
  m.attr("IK_TOLERANCE") = defaults.tolerance;
  m.attr("IK_DAMPING") = defaults.damping;
  m.attr("IK_MAX_ITERATIONS") = defaults.max_iterations;
  m.attr("IK_RESTARTS") = defaults.restarts;
  m.attr("IK_SEED_BANK") = defaults.seed_bank;
  m.attr("SEED_BANK_STARTS") = IKOptions::kBankStarts;  // not an option: no IK_ prefix

  // The numerical IK's options, bound as they are (ruckig's InputParameter): the Python
  // IKOptions (cukekin.model._ik_options) validates the values and fills one of these once per
  // solver; its defaults are this struct's. pose, the equality rows and cancel are the
  // call's (Robot.ik sets them on its own copy).
  nb::class_<IKOptions>(m, "IKOptions", "The numerical IK's options (src/core/pinocchio/arm.hpp).")
      .def(nb::init<>())
      .def_rw("weights", &IKOptions::weights, "Six weights of the error rows [v; w].")
      .def_rw("tolerance", &IKOptions::tolerance, "On the weighted error norm [m, rad].")
      .def_rw("damping", &IKOptions::damping, "Floor of the LM damping.")
      .def_rw("max_iterations", &IKOptions::max_iterations, "Iterations per start.")
      .def_rw("restarts", &IKOptions::restarts, "Random starts after the first.")
      .def_rw("seed", &IKOptions::seed, "Seed of the random starts and of the seed bank.")
      .def_rw("seed_bank", &IKOptions::seed_bank,
              "Configurations in the seed bank whose nearest poses start a target (0: none).");

  nb::class_<GeometryHandle>(
      m, "Geometry",
      "The arm's collision shapes that its Robot keeps (Robot.keep_geometry): read-only, "
      "shared by every CollisionChecker of the arm. The arrays are new copies.")
      .def_prop_ro("count", [](const GeometryHandle& g) { return g.shapes->size(); })
      .def_prop_ro("names", [](const GeometryHandle& g) { return g.shapes->names; })
      .def_prop_ro("links", [](const GeometryHandle& g) { return g.shapes->links; })
      .def_prop_ro("kinds", [](const GeometryHandle& g) { return array_copy(g.shapes->kinds, 0); }, nb::rv_policy::move,
                   "Shape codes (n,) (_core.col.SHAPE_...).")
      .def_prop_ro("params",
                   [](const GeometryHandle& g) { return array_copy(g.shapes->params, 3); }, nb::rv_policy::move,
                   "Sizes [m] (n, 3); a mesh's: its vertex and triangle counts, 0.")
      .def_prop_ro("placements",
                   [](const GeometryHandle& g) { return array_copy(g.shapes->placements, 12); }, nb::rv_policy::move,
                   "Shape-to-joint placements (n, 12): the rotation row-major, the translation.")
      .def_prop_ro("joints", [](const GeometryHandle& g) { return array_copy(g.shapes->joints, 0); }, nb::rv_policy::move,
                   "Pinocchio joint indices (n,).")
      .def_prop_ro("vertices",
                   [](const GeometryHandle& g) { return array_copy(g.shapes->vertices, 3); }, nb::rv_policy::move,
                   "The mesh shapes' vertices [m] (V, 3), in the order of the mesh shapes.")
      .def_prop_ro("triangles",
                   [](const GeometryHandle& g) { return array_copy(g.shapes->triangles, 3); }, nb::rv_policy::move,
                   "Their triangles (T, 3), vertex indices within their mesh.")
      .def_prop_ro(
          "inner_balls",
          [](const GeometryHandle& g) -> std::optional<std::vector<std::vector<double>>> {
            const auto* kept = g.shapes->derived->inner.load(std::memory_order_acquire);
            if (kept == nullptr) return std::nullopt;
            return *kept;
          },
          "The links' inner balls (rows x, y, z, radius [m] per shape, in its frame) that the "
          "arm's first CollisionChecker computed and every later one reuses; None before.");

  nb::class_<Robot>(m, "Robot",
                    "A Pinocchio model held in C++ (read-only, shared by threads): the one "
                    "copy that the kinematics, the numerical IK and the collision Checker share.")
      .def_static("from_urdf_xml", &Robot::from_urdf_xml, nb::arg("xml"), nb::arg("mimic") = true,
                  "Parse URDF text with pinocchio::urdf::buildModelFromXML (mimic: honour <mimic>).")
      .def_static("from_serialized", &Robot::from_serialized, nb::arg("text"),
                  "Load the text of pinocchio.Model.saveToString() (a model built in Python).")
      .def(
          "geometry",
          [](const Robot& self, const std::string& key) -> std::optional<GeometryHandle> {
            auto shapes = self.geometry(key);
            if (!shapes) return std::nullopt;
            return GeometryHandle{std::move(shapes)};
          },
          nb::arg("key"), "The collision geometry kept under key, or None.")
      .def(
          "keep_geometry",
          [](const Robot& self, const std::string& key, std::vector<std::string> names,
             std::vector<std::string> links, In<std::int32_t> kinds, In<double> params,
             In<double> placements, In<std::int32_t> joints, In<double> vertices,
             In<std::int32_t> triangles) {
            ArmGeometry shapes;
            shapes.names = std::move(names);
            shapes.links = std::move(links);
            shapes.kinds.assign(kinds.data(), kinds.data() + kinds.size());
            shapes.params.assign(params.data(), params.data() + params.size());
            shapes.placements.assign(placements.data(), placements.data() + placements.size());
            shapes.joints.assign(joints.data(), joints.data() + joints.size());
            shapes.vertices.assign(vertices.data(), vertices.data() + vertices.size());
            shapes.triangles.assign(triangles.data(), triangles.data() + triangles.size());
            return GeometryHandle{self.keep_geometry(key, std::move(shapes))};  // ValueError
          },
          nb::arg("key"), nb::arg("names"), nb::arg("links"), nb::arg("kinds"),
          nb::arg("params"), nb::arg("placements"), nb::arg("joints"), nb::arg("vertices"),
          nb::arg("triangles"),
          "Keep the arm's collision shapes under key (names, links, kinds, joints (n,), params "
          "(n, 3), placements (n, 12), vertices (V, 3), triangles (T, 3)) unless some are kept "
          "there already; returns the Geometry kept (the first wins). ValueError for sizes "
          "that do not fit or a joint that is not the model's.")
      .def_prop_ro("nq", &Robot::nq)
      .def_prop_ro("nv", &Robot::nv)
      .def("frame_names", &Robot::frame_names)
      .def(
          "has_chain",
          [](const Robot& self, std::size_t frame) {
            return self.has_chain(checked_frame(self, frame));
          },
          nb::arg("frame"),
          "Whether fk and jacobian of the frame run the chain kernels, not Pinocchio's.")
      .def("joint_names", &Robot::joint_names)
      .def("lower", &Robot::lower)
      .def("upper", &Robot::upper)
      .def("velocity_limit", &Robot::velocity_limit)
      .def("neutral", &Robot::neutral)
      .def("bounded", &Robot::bounded)
      .def(
          "joint_reads",
          [](const Robot& self) {
            nb::list out;
            for (const auto& r : self.joint_reads())
              out.append(nb::make_tuple(r.kind, r.q, r.nq, r.scaling, r.offset));
            return out;
          },
          nb::sig("def joint_reads(self) -> list[tuple[str, int, int, float, float]]"),
          "Per joint, the universe first: (the shortname of its motion, a mimic joint's that of "
          "the joint it copies; its first q entry; how many; scaling; offset): the joint's "
          "value is scaling * q[first] + offset.")
      .def(
          "fk",
          [](const Robot& self, std::size_t frame, In<double> q, Out<double> out) {
            const auto nq = static_cast<std::size_t>(self.nq());
            const std::size_t n = q.size() / nq;
            require(q.size() == n * nq && out.size() == 16 * n, "fk: q is (n, nq), out (n, 4, 4)");
            checked_frame(self, frame);
            cukekin::bindings::Interrupt interrupt;  // Ctrl-C stops a big batch
            std::size_t bad = n;
            {
              cukekin::bindings::Released release;
              bad = self.fk(frame, q.data(), n, out.data(), &interrupt);
            }
            interrupt.raise_if_stopped();
            return cukekin::bindings::row_or_none(bad, n);
          },
          nb::arg("frame"), nb::arg("q"), nb::arg("out"),
          "Frame-to-base transforms of n configurations into out (n, 4, 4); returns the first "
          "row of q holding a NaN or an infinity, or -1.")
      .def(
          "jacobian",
          [](const Robot& self, std::size_t frame, In<double> q, Out<double> out) {
            const auto nq = static_cast<std::size_t>(self.nq());
            const auto nv = static_cast<std::size_t>(self.nv());
            const std::size_t n = q.size() / nq;
            require(q.size() == n * nq && out.size() == 6 * nv * n,
                    "jacobian: q is (n, nq), out (n, 6, nv)");
            checked_frame(self, frame);
            cukekin::bindings::Interrupt interrupt;  // Ctrl-C stops a big batch
            std::size_t bad = n;
            {
              cukekin::bindings::Released release;
              bad = self.jacobian(frame, q.data(), n, out.data(), &interrupt);
            }
            interrupt.raise_if_stopped();
            return cukekin::bindings::row_or_none(bad, n);
          },
          nb::arg("frame"), nb::arg("q"), nb::arg("out"),
          "LOCAL_WORLD_ALIGNED frame Jacobians (rows [v; w]) into out (n, 6, nv); returns the "
          "first row of q holding a NaN or an infinity, or -1.")
      .def(
          "fk1",
          [](const Robot& self, std::size_t frame, nb::handle q) {
            return single_frame(self, frame, q, 4, 4, [&](const double* v, double* out) {
              self.fk(frame, v, 1, out);
            });
          },
          nb::arg("frame"), nb::arg("q").none(),
          nb::sig("def fk1(self, frame: int, q: object | None) -> NDArray[numpy.float64] | None"),
          "One transform (4, 4) of a plain q (nq,); None if q is not plain or not finite.")
      .def(
          "jacobian1",
          [](const Robot& self, std::size_t frame, nb::handle q) {
            return single_frame(self, frame, q, 6, self.nv(), [&](const double* v, double* out) {
              self.jacobian(frame, v, 1, out);
            });
          },
          nb::arg("frame"), nb::arg("q").none(),
          nb::sig("def jacobian1(self, frame: int, q: object | None) -> NDArray[numpy.float64] | None"),
          "One Jacobian (6, nv) of a plain q (nq,); None if q is not plain or not finite.")
      .def(
          "ik",
          [](const Robot& self, std::size_t frame, In<double> targets, bool pose,
             nb::object seeds_obj, const IKOptions& given, In<double> eq_a, In<double> eq_b,
             Out<double> q_out, Out<std::int8_t> status, Out<double> error,
             Out<std::int32_t> iterations, Out<std::int32_t> attempts) {
            const auto nq = static_cast<std::size_t>(self.nq());
            const std::size_t width = pose ? 16 : 3;
            const std::size_t n = targets.size() / width;
            require(targets.size() == n * width, "ik: targets is (n, 4, 4) or (n, 3)");
            require(q_out.size() == n * nq && status.size() == n && error.size() == n &&
                        iterations.size() == n && attempts.size() == n,
                    "ik: outputs of n rows");
            checked_frame(self, frame);
            IKOptions options = given;  // a copy: the bound object is shared, the call's own
            options.pose = pose;
            const auto nv = static_cast<std::size_t>(self.nv());
            const std::size_t k = eq_b.size();
            // Sizes only (the values, the budgets and k <= 64 are the Python layer's checks).
            require(eq_a.size() == k * nv && (k == 0 || nq == nv),
                    "ik: equality A is (k, nv) and b (k,), on a model with nq == nv");
            options.eq_a = eq_a.data();
            options.eq_b = eq_b.data();
            options.eq_rows = static_cast<int>(k);
            const double* seeds = nullptr;
            std::size_t seed_rows = 0;
            In<double> seed_array;
            if (!seeds_obj.is_none()) {
              seed_array = nb::cast<In<double>>(seeds_obj);
              seed_rows = seed_array.size() / nq;
              require(seed_array.size() == seed_rows * nq && (seed_rows == 1 || seed_rows == n),
                      "ik: seeds is (1, nq) or (n, nq)");
              seeds = seed_array.data();
            }
            cukekin::bindings::Interrupt interrupt;
            options.cancel = &interrupt;
            {
              cukekin::bindings::Released release;
              self.ik(frame, targets.data(), n, seeds, seed_rows, options, q_out.data(),
                      status.data(), error.data(), iterations.data(), attempts.data());
            }
            interrupt.raise_if_stopped();
          },
          nb::arg("frame"), nb::arg("targets"), nb::arg("pose"), nb::arg("seeds").none(),
          nb::arg("options"), nb::arg("eq_a"), nb::arg("eq_b"), nb::arg("q_out"),
          nb::arg("status"), nb::arg("error"), nb::arg("iterations"), nb::arg("attempts"),
          "Batched Levenberg-Marquardt IK with options (an IKOptions) into q_out (n, nq),\n"
          "status, error, iterations, attempts (n); pose: targets are (n, 4, 4), else (n, 3).");
}

}  // namespace

void cukekin::bindings::bind_robot(nb::module_& m) { bind(m); }

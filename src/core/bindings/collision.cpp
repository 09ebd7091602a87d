// cukekin._core.col: batched collision checks of a Robot against a scene, on coal.
//
// Thin bindings: the Python layer (cukekin.collision._checker) validates shapes, dtypes
// and values and builds the arrays; this file checks sizes only. The GIL is released
// around every batch kernel, which stops on Ctrl-C (bindings/interrupt.hpp). The
// single-configuration entry point (free_one) reads a plain float64 array or a list of floats
// through numpy's C API (plain.hpp), keeps the GIL (one check costs about what releasing it
// does) and returns None when q is not plain or not finite, so that the caller takes its
// general path, which validates and raises.
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <tuple>

#include "bindings/geometry.hpp"
#include "bindings/interrupt.hpp"
#include "bindings/modules.hpp"
#include "bindings/ndarray.hpp"
#include "bindings/plain.hpp"
#include "collision/checker.hpp"
#include "collision/fused.hpp"
#include "collision/mesh_file.hpp"

namespace nb = nanobind;
using cukekin::col::Checker;
using cukekin::col::Prune;
using cukekin::col::Shapes;

using namespace cukekin::bindings;  // In, Out, require, Interrupt

namespace {

Shapes shapes(const In<std::int32_t>& kinds, const In<double>& params,
              const In<double>& placements, const std::int32_t* joints) {
  Shapes s;
  s.n = kinds.size();
  require(params.size() == 3 * s.n && placements.size() == 12 * s.n,
          "shapes: kinds (n,), params (n, 3), placements (n, 12)");
  s.kinds = kinds.data();
  s.params = params.data();
  s.placements = placements.data();
  s.joints = joints;
  return s;
}

std::size_t rows(const Checker& self, const In<double>& q) {
  const auto nq = static_cast<std::size_t>(self.nq());
  const std::size_t n = q.size() / nq;
  require(q.size() == n * nq, "q is (n, nq)");
  return n;
}

// Margins [m] are numbers, and >= 0 where the checker has a mesh: coal refuses a negative
// one on a mesh, by an exception that a worker thread could not pass on. (A negative
// margin on primitives asks for a penetration deeper than it: the path checks use -1 m to
// leave a shape's scene pairs out.)
bool margins_ok(const Checker& self, double margin, const In<double>& values) {
  const bool meshes = self.meshes();
  const auto ok = [meshes](double m) { return m == m && (!meshes || m >= 0); };
  if (!ok(margin)) return false;
  const double* v = values.data();
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!ok(margin + v[i])) return false;
  return true;
}

// One margin, as margins_ok's (the checker's shapes read only for a negative one: free_one's
// cost stays ~1 us with a big cloud).
bool margin_ok(const Checker& self, double margin) {
  return margin == margin && (margin >= 0 || !self.meshes());
}

// bind_col's body, in this file's anonymous namespace: its helpers are found before the
// kernels' names of namespace cukekin (via_plan, single...), as at global scope.
void bind(nb::module_& m) {
  m.doc() = "Batched collision checks of an arm against a scene and itself (coal's C++ library).";
  if (_import_array() < 0) throw nb::python_error();
  m.attr("PRUNE_SPHERES") = static_cast<int>(Prune::spheres);
  m.attr("PRUNE_CAPSULES") = static_cast<int>(Prune::capsules);
  m.attr("PRUNE_NONE") = static_cast<int>(Prune::none);
  m.attr("PRUNE_UNFUSED") = static_cast<int>(Prune::unfused);
  m.attr("PRUNE_FUSED") = static_cast<int>(Prune::fused);
  m.attr("FUSED_LANES") = cukekin::col::kLanes;
  m.attr("FUSED_FREE") = static_cast<int>(cukekin::col::kFusedFree);
  m.attr("FUSED_OPEN") = static_cast<int>(cukekin::col::kFusedOpen);
  m.attr("FUSED_HIT") = static_cast<int>(cukekin::col::kFusedHit);
  m.attr("INNER_DEPTH") = cukekin::col::kInnerDepth;
  m.attr("GJK_TOLERANCE") = cukekin::col::kGJKTolerance;
  m.attr("SHAPE_SPHERE") = static_cast<int>(cukekin::col::SHAPE_SPHERE);
  m.attr("SHAPE_BOX") = static_cast<int>(cukekin::col::SHAPE_BOX);
  m.attr("SHAPE_CAPSULE") = static_cast<int>(cukekin::col::SHAPE_CAPSULE);
  m.attr("SHAPE_CYLINDER") = static_cast<int>(cukekin::col::SHAPE_CYLINDER);
  m.attr("SHAPE_MESH") = static_cast<int>(cukekin::col::SHAPE_MESH);
  m.attr("MESH_FORMATS") = cukekin::col::kMeshFormats;

  m.def(
      "load_mesh_file",
      [](nb::bytes path_bytes, double sx, double sy, double sz, std::uint64_t max_bytes,
         std::uint64_t max_triangles) {
        const std::string path(path_bytes.c_str(), path_bytes.size());  // os.fsencode's bytes
        const double scale[3] = {sx, sy, sz};
        cukekin::col::MeshData data;
        std::string error;
        {
          cukekin::bindings::Released release;  // bounded by the caps: no Ctrl-C poll needed
          try {
            data = cukekin::col::load_mesh_file(path, scale, max_bytes, max_triangles);
          } catch (const cukekin::col::MeshFileError& exc) {
            error = exc.what();
          } catch (const std::exception& exc) {  // assimp's own (bad_alloc...)
            error = std::string("could not be read: ") + exc.what();
          }
        }
        if (!error.empty()) {  // file names need not be UTF-8: their bytes escaped
          PyObject* text = PyUnicode_DecodeUTF8(error.data(), static_cast<Py_ssize_t>(error.size()),
                                                "backslashreplace");
          if (text != nullptr) {
            PyErr_SetObject(PyExc_ValueError, text);
            Py_DECREF(text);
          }
          throw nb::python_error();
        }
        const std::size_t v = data.vertices.size() / 3, t = data.triangles.size() / 3;
        auto* vertices = new std::vector<double>(std::move(data.vertices));
        auto* triangles = new std::vector<std::int32_t>(std::move(data.triangles));
        nb::capsule own_v(vertices, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
        nb::capsule own_t(triangles,
                          [](void* p) noexcept { delete static_cast<std::vector<std::int32_t>*>(p); });
        nb::ndarray<nb::numpy, double> va(vertices->data(), {v, 3}, own_v);
        nb::ndarray<nb::numpy, std::int32_t> ta(triangles->data(), {t, 3}, own_t);
        return std::make_tuple(va, ta);
      },
      nb::arg("path"), nb::arg("sx"), nb::arg("sy"), nb::arg("sz"), nb::arg("max_bytes"),
      nb::arg("max_triangles"),
      "(vertices (V, 3), triangles (T, 3) int32) of a mesh file (its path as "
      "bytes) read by assimp through checked opens (regular files, max_bytes in all; see "
      "mesh_file.hpp); ValueError otherwise, its message what is wrong with the file.");

  nb::class_<Checker>(m, "Checker", "An arm's shapes and a scene's, held in C++ (read-only).")
      .def(
          "__init__",
          [](Checker* self, const cukekin::pin::Robot& robot, In<std::int32_t> arm_kinds,
             In<double> arm_params, In<double> arm_placements, In<std::int32_t> arm_joints,
             In<double> arm_vertices, In<std::int32_t> arm_triangles, In<std::int32_t> scene_kinds, In<double> scene_params, In<double> scene_placements,
             In<std::int32_t> pairs) {
            require(arm_joints.size() == arm_kinds.size(), "arm_joints: one per arm shape");
            require(pairs.size() % 2 == 0, "pairs is (p, 2)");
            require(arm_vertices.size() % 3 == 0 && arm_triangles.size() % 3 == 0,
                    "arm_vertices is (V, 3), arm_triangles (T, 3)");
            Shapes arm = shapes(arm_kinds, arm_params, arm_placements, arm_joints.data());
            arm.vertices = arm_vertices.data();
            arm.vertex_count = arm_vertices.size() / 3;
            arm.triangles = arm_triangles.data();
            arm.triangle_count = arm_triangles.size() / 3;
            Shapes scene = shapes(scene_kinds, scene_params, scene_placements, nullptr);
            scene.vertices = arm.vertices;  // the scene's meshes take the ones after the arm's
            scene.vertex_count = arm.vertex_count;
            scene.triangles = arm.triangles;
            scene.triangle_count = arm.triangle_count;
            cukekin::bindings::Interrupt interrupt;
            bool cancelled = false;
            {
              cukekin::bindings::Released release;  // a big cloud takes seconds: Ctrl-C stops it
              try {
                new (self) Checker(robot, arm, scene, pairs.data(), pairs.size() / 2,
                                   &interrupt);
              } catch (const cukekin::col::Cancelled&) {
                cancelled = true;
              }
            }
            if (cancelled) interrupt.raise_if_stopped();
          },
          nb::arg("robot"), nb::arg("arm_kinds"), nb::arg("arm_params"),
          nb::arg("arm_placements"), nb::arg("arm_joints"), nb::arg("arm_vertices"),
          nb::arg("arm_triangles"), nb::arg("scene_kinds"),
          nb::arg("scene_params"), nb::arg("scene_placements"), nb::arg("pairs"),
          "Build from the arm's Robot (q is the robot's; its mimic joints are expanded here), "
          "the arm's shapes on its joints (a mesh "
          "shape takes the next of arm_vertices (V, 3) and arm_triangles (T, 3)), the "
          "scene's shapes in the base frame (its meshes take the next ones after the arm's) "
          "and the self pairs (p, 2).")
      .def(
          "__init__",
          [](Checker* self, const cukekin::pin::Robot& robot,
             const cukekin::bindings::GeometryHandle& links, In<std::int32_t> tool_kinds,
             In<double> tool_params, In<double> tool_placements, In<std::int32_t> tool_joints,
             In<std::int32_t> scene_kinds, In<double> scene_params, In<double> scene_placements,
             In<double> scene_vertices, In<std::int32_t> scene_triangles,
             In<std::int32_t> pairs) {
            require(tool_joints.size() == tool_kinds.size(), "tool_joints: one per tool shape");
            require(pairs.size() % 2 == 0, "pairs is (p, 2)");
            require(scene_vertices.size() % 3 == 0 && scene_triangles.size() % 3 == 0,
                    "scene_vertices is (V, 3), scene_triangles (T, 3)");
            Shapes tool = shapes(tool_kinds, tool_params, tool_placements, tool_joints.data());
            Shapes scene = shapes(scene_kinds, scene_params, scene_placements, nullptr);
            scene.vertices = scene_vertices.data();
            scene.vertex_count = scene_vertices.size() / 3;
            scene.triangles = scene_triangles.data();
            scene.triangle_count = scene_triangles.size() / 3;
            cukekin::bindings::Interrupt interrupt;
            bool cancelled = false;
            {
              cukekin::bindings::Released release;  // a big cloud takes seconds: Ctrl-C stops it
              try {
                new (self) Checker(robot, *links.shapes, tool, scene, pairs.data(),
                                   pairs.size() / 2, &interrupt);
              } catch (const cukekin::col::Cancelled&) {
                cancelled = true;
              }
            }
            if (cancelled) interrupt.raise_if_stopped();
          },
          nb::arg("robot"), nb::arg("links"), nb::arg("tool_kinds"), nb::arg("tool_params"),
          nb::arg("tool_placements"), nb::arg("tool_joints"), nb::arg("scene_kinds"),
          nb::arg("scene_params"), nb::arg("scene_placements"), nb::arg("scene_vertices"),
          nb::arg("scene_triangles"), nb::arg("pairs"),
          "Build from the arm's Robot and the collision geometry it keeps (links: "
          "Robot.keep_geometry's, shared by the arm's checkers), the end-effector's primitives "
          "on the robot's joints (tool_...), the scene's shapes in the base frame (a mesh takes "
          "the next of scene_vertices (V, 3) and scene_triangles (T, 3)) and the self pairs "
          "(p, 2), which index the links' shapes, then the tool's.")
      .def_prop_ro("nq", &Checker::nq)
      .def_prop_ro("arm_count", &Checker::arm_count)
      .def_prop_ro("scene_count", &Checker::scene_count)
      .def_prop_ro("pair_count", &Checker::pair_count)
      .def_prop_ro("fused", &Checker::fused)
      .def(
          "free",
          [](const Checker& self, In<double> q, double margin, bool self_collision,
             Out<std::uint8_t> out, int prune) {
            const std::size_t n = rows(self, q);
            require(out.size() == n, "free: out is (n,)");
            require(prune >= 0 && prune <= 4,
                    "free: prune is PRUNE_SPHERES, _CAPSULES, _NONE, _UNFUSED or _FUSED");
            require(margin_ok(self, margin),
                    "free: margin is a number, >= 0 where there are meshes");
            cukekin::bindings::Interrupt interrupt;
            {
              cukekin::bindings::Released release;
              self.free(q.data(), n, margin, self_collision, out.data(), &interrupt, nullptr,
                        nullptr, static_cast<Prune>(prune));
            }
            interrupt.raise_if_stopped();
          },
          nb::arg("q"), nb::arg("margin"), nb::arg("self_collision"), nb::arg("out"),
          nb::arg("prune") = 0,
          "1 per configuration (n, nq) with no pair closer than margin, into out (n,); "
          "prune: how pairs are pruned before coal (PRUNE_*: the same answers).")
      .def(
          "self_hits",
          [](const Checker& self, In<double> q, Out<std::uint8_t> out) {
            const std::size_t n = rows(self, q);
            require(out.size() == n * self.pair_count(), "self_hits: out is (n, pair_count)");
            cukekin::bindings::Interrupt interrupt;
            {
              cukekin::bindings::Released release;
              self.self_hits(q.data(), n, out.data(), &interrupt);
            }
            interrupt.raise_if_stopped();
          },
          nb::arg("q"), nb::arg("out"),
          "1 where self pair p of configuration i (n, nq) is in contact (coal, exact, no "
          "margin), into out (n, pair_count).")
      .def(
          "free_one",
          [](const Checker& self, nb::handle q, double margin, bool self_collision) -> nb::object {
            require(margin_ok(self, margin),
                    "free_one: margin is a number, >= 0 where there are meshes");
            const auto n = static_cast<std::size_t>(self.nq());
            double scratch[kMaxJoints];
            const double* values = n <= kMaxJoints ? plain_row(q.ptr(), n, scratch) : nullptr;
            if (values == nullptr || !all_finite(values, n)) return nb::none();
            return nb::bool_(self.free_one(values, margin, self_collision));
          },
          nb::arg("q").none(), nb::arg("margin"), nb::arg("self_collision"),
          nb::sig("def free_one(self, q: object | None, margin: float, self_collision: bool) -> bool | None"),
          "free of one plain configuration (nq,) on this thread; None if q is not plain "
          "or not finite.")
      .def(
          "balls",
          [](const Checker& self, std::size_t shape, bool fine) {
            require(shape < self.arm_count(), "balls: shape < arm_count");
            return self.balls(shape, fine);
          },
          nb::arg("shape"), nb::arg("fine"),
          "Arm shape's coarse or fine balls as a flat list of (x, y, z, radius) [m] rows in "
          "its frame.")
      .def(
          "leaf_balls",
          [](const Checker& self, std::size_t shape) {
            require(shape < self.arm_count(), "leaf_balls: shape < arm_count");
            return self.leaf_balls(shape);
          },
          nb::arg("shape"),
          "Arm shape's leaf balls (the third level, under its fine balls) as a flat list of "
          "(x, y, z, radius) [m] rows in its frame.")
      .def(
          "leaf_groups",
          [](const Checker& self, std::size_t shape) {
            require(shape < self.arm_count(), "leaf_groups: shape < arm_count");
            return self.leaf_groups(shape);
          },
          nb::arg("shape"),
          "first (fine + 1,): fine ball j's leaf balls are [first[j], first[j + 1]).")
      .def(
          "inner_balls",
          [](const Checker& self, std::size_t shape) {
            require(shape < self.arm_count(), "inner_balls: shape < arm_count");
            return self.inner_balls(shape);
          },
          nb::arg("shape"),
          "Arm shape's inner balls (inside its solid; none for a mesh that does not close) as "
          "a flat list of (x, y, z, radius) [m] rows in its frame.")
      .def(
          "deep_hull",
          [](const Checker& self, std::size_t shape) {
            require(shape < self.arm_count(), "deep_hull: shape < arm_count");
            return self.deep_hull(shape);
          },
          nb::arg("shape"),
          "Arm shape's deep hull (a convex solid inside a closed mesh's solid; none for a "
          "primitive or another mesh) as a flat list of (nx, ny, nz, offset) rows in its "
          "frame: x is inside when n . x < offset for every row.")
      .def(
          "ball_groups",
          [](const Checker& self, std::size_t shape) {
            require(shape < self.arm_count(), "ball_groups: shape < arm_count");
            return self.ball_groups(shape);
          },
          nb::arg("shape"),
          "first (coarse + 1,): coarse ball i's fine balls are [first[i], first[i + 1]).")
      .def(
          "free_extra",
          [](const Checker& self, In<double> q, double margin, bool self_collision,
             In<double> extra, Out<std::uint8_t> out) {
            const std::size_t n = rows(self, q);
            require(out.size() == n, "free_extra: out is (n,)");
            require(extra.size() == n * (self.arm_count() + self.pair_count()),
                    "free_extra: extra is (n, arm_count + pair_count)");
            require(margins_ok(self, margin, extra),
                    "free_extra: margin + extra are numbers, >= 0 where there are meshes");
            cukekin::bindings::Interrupt interrupt;
            {
              cukekin::bindings::Released release;
              self.free(q.data(), n, margin, self_collision, out.data(), &interrupt,
                        extra.data());
            }
            interrupt.raise_if_stopped();
          },
          nb::arg("q"), nb::arg("margin"), nb::arg("self_collision"), nb::arg("extra"),
          nb::arg("out"),
          "free with margins added per row (n, arm_count + pair_count): one per arm shape "
          "(its scene pairs), then one per self pair.")
      .def(
          "free_skip",
          [](const Checker& self, In<double> q, double margin, bool self_collision,
             In<std::int32_t> skip, Out<std::uint8_t> out) {
            const std::size_t n = rows(self, q);
            require(out.size() == n, "free_skip: out is (n,)");
            require(skip.size() == 2 * n, "free_skip: skip is (n, 2)");
            require(margin_ok(self, margin),
                    "free_skip: margin is a number, >= 0 where there are meshes");
            const std::int32_t* s = skip.data();
            const auto count = static_cast<std::int64_t>(self.scene_count());
            for (std::size_t i = 0; i < n; ++i)
              require(s[2 * i] >= 0 && s[2 * i] <= s[2 * i + 1] && s[2 * i + 1] <= count,
                      "free_skip: skip rows are 0 <= first <= end <= scene_count");
            cukekin::bindings::Interrupt interrupt;
            {
              cukekin::bindings::Released release;
              self.free(q.data(), n, margin, self_collision, out.data(), &interrupt, nullptr,
                        s);
            }
            interrupt.raise_if_stopped();
          },
          nb::arg("q"), nb::arg("margin"), nb::arg("self_collision"), nb::arg("skip"),
          nb::arg("out"),
          "free with, per row, the scene rows [skip[i, 0], skip[i, 1]) left out (n, 2): what "
          "the gripper may touch.")
      .def(
          "fused_verdicts",
          [](const Checker& self, In<double> q, double margin, bool self_collision,
             Out<std::uint8_t> out) {
            const std::size_t n = rows(self, q);
            require(out.size() == n, "fused_verdicts: out is (n,)");
            cukekin::bindings::Released release;
            self.fused_verdicts(q.data(), n, margin, self_collision, out.data());
          },
          nb::arg("q"), nb::arg("margin"), nb::arg("self_collision"), nb::arg("out"),
          "What the fused kernel's balls alone say of each configuration (n, nq): out[i] = "
          "FUSED_FREE (proven free), FUSED_OPEN (left to the exact path) or FUSED_HIT "
          "(proven colliding).")
      .def(
          "first_not_free",
          [](const Checker& self, In<double> q, double margin, bool self_collision,
             In<double> extra) {
            const std::size_t n = rows(self, q);
            require(extra.size() == 0 || extra.size() == n * (self.arm_count() + self.pair_count()),
                    "first_not_free: extra is empty or (n, arm_count + pair_count)");
            require(margins_ok(self, margin, extra),
                    "first_not_free: margin + extra are numbers, >= 0 where there are meshes");
            cukekin::bindings::Interrupt interrupt;
            std::size_t first = 0;
            {
              cukekin::bindings::Released release;
              first = self.first_not_free(q.data(), n, margin, self_collision,
                                          extra.size() == 0 ? nullptr : extra.data(), &interrupt);
            }
            interrupt.raise_if_stopped();
            return first;
          },
          nb::arg("q"), nb::arg("margin"), nb::arg("self_collision"), nb::arg("extra"),
          "Index of the first configuration (n, nq) of an edge that is not free (n: all "
          "free), on this thread; extra: empty or margins (n, arm_count + pair_count) as "
          "free_extra's.")
      .def(
          "clearance",
          [](const Checker& self, In<double> q, bool self_collision, Out<double> distance,
             Out<std::int32_t> arm, Out<std::int32_t> other) {
            const std::size_t n = rows(self, q);
            require(distance.size() == n && arm.size() == n && other.size() == n,
                    "clearance: outputs are (n,)");
            cukekin::bindings::Interrupt interrupt;
            {
              cukekin::bindings::Released release;
              self.clearance(q.data(), n, self_collision, distance.data(), arm.data(),
                             other.data(), &interrupt);
            }
            interrupt.raise_if_stopped();
          },
          nb::arg("q"), nb::arg("self_collision"), nb::arg("distance"), nb::arg("arm"),
          nb::arg("other"),
          "Smallest signed distance [m] per configuration and its pair (arm shape; scene "
          "shape >= 0, or -1 - arm shape) into distance, arm, other (n,).");
}

}  // namespace

void cukekin::bindings::bind_col(nb::module_& m) { bind(m); }

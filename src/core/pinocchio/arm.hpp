// The Robot: a Pinocchio model held once in C++, with its batched kinematics and numerical IK.
//
// Every kernel that needs the robot takes a Robot (the collision Checker, collision/checker.hpp,
// is built from one): the model is parsed once and never crosses as text between them.
// This header is free of Pinocchio: the bindings include it without compiling Pinocchio's
// templates. Every kernel takes row-major spans, fills outputs the caller allocated, and
// reports per row (a status code) instead of throwing inside its loop.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/cancel.hpp"
#include "common/status.hpp"

namespace cukekin::pin {

struct ModelImpl;  // a pinocchio::Model and what the kernels need of it
struct SeedBank;   // the numerical IK's seed bank (seed_bank.hpp)

// The options of the numerical IK. These defaults are the library's only ones: the
// binding exports them (_core.robot.IK_TOLERANCE...) and cukekin.IK_DEFAULTS reads them there.
struct IKOptions {
  bool pose = true;                     // targets are 4x4 poses (16 values) or positions (3)
  std::array<double, 6> weights{};      // position (base axes), rotation (tool axes)
  double tolerance = 1e-12;             // on the weighted error norm [m, rad]
  double damping = 1e-12;               // floor of the LM damping
  int max_iterations = 30;              // per start
  int restarts = 50;                    // starts after the first
  std::uint64_t seed = 0;               // random starts are a function of (seed, the target)
  // Configurations sampled inside the limits (a function of seed) whose tool poses the IK
  // keeps (seed_bank.hpp, built once per Robot, frame, size and seed): a target's first
  // start (unless the caller gave seeds) and its next kBankStarts - 1 restarts begin at the
  // kBankStarts entries whose poses are nearest it, the others at random. 0: no bank (the
  // first start at the neutral configuration, the restarts random).
  int seed_bank = 4096;
  static constexpr int kBankStarts = 16;
  const double* eq_a = nullptr;         // eq_rows x nv, row-major: extra rows A q = b
  const double* eq_b = nullptr;         // (only on models with nq == nv)
  int eq_rows = 0;
  // Cancellation (Ctrl-C, common/cancel.hpp): the kernel stops between starts once
  // cancel says so. The rows left then are not solved (their outputs are unspecified):
  // the binding raises and drops them.
  Cancel* cancel = nullptr;
};

// How a joint reads q: the motion of the joint it moves as (a mimic joint's: the joint it
// copies, Pinocchio's JointModelMimic), the first q entry and how many it reads, and the
// factor and offset applied (1 and 0 except for mimic joints: value = scaling q[q] + offset).
struct JointRead {
  std::string kind;  // Pinocchio's shortname: "JointModelRZ", "JointModelPY"...
  int q = -1;        // -1 for the universe
  int nq = 0;
  double scaling = 1.0;
  double offset = 0.0;
};

// The arm's own collision shapes, owned: what collision/checker.hpp's Shapes points at
// (kinds and their three parameters, a placement in the joint's frame as 12 values: the
// rotation row-major, then the translation; the joint; a mesh shape's vertices [m] and
// triangles, concatenated in the order of the mesh shapes), with each shape's name and link.
// Built once per arm by the Python layer (cukekin.collision._geometry: the URDF's
// <collision> elements, read with Pinocchio's parser and our checked mesh reader) and kept
// by the Robot (Robot::keep_geometry), so that every Checker of the arm takes the same one.
// Immutable once kept: shared by checkers and threads.
struct ArmGeometry {
  std::vector<std::string> names, links;  // n each
  std::vector<std::int32_t> kinds;        // n (col::ShapeKind)
  std::vector<double> params;             // n x 3
  std::vector<double> placements;         // n x 12
  std::vector<std::int32_t> joints;       // n Pinocchio joint indices
  std::vector<double> vertices;           // V x 3
  std::vector<std::int32_t> triangles;    // T x 3
  std::uint64_t serial = 0;               // the model's (ModelImpl::serial) it was kept by
  std::size_t size() const { return kinds.size(); }
  // What the collision Checker derives from these shapes once per arm (its inner balls:
  // collision/inner.hpp, per shape rows of x, y, z, radius [m]), filled by the first Checker
  // that needs it and read by every later one. Lock-free like the store (a fork never
  // inherits a held lock): set once, never changed, freed with the geometry.
  struct Derived {
    std::atomic<const std::vector<std::vector<double>>*> inner{nullptr};
    Derived() = default;
    Derived(const Derived&) = delete;
    Derived& operator=(const Derived&) = delete;
    ~Derived() { delete inner.load(); }
  };
  std::unique_ptr<Derived> derived = std::make_unique<Derived>();
  static constexpr std::int32_t kMeshKind = 4;  // col::SHAPE_MESH (checker.cpp asserts it)
};

// Whether the mesh shapes among n (kinds, params n x 3: a mesh's are its vertex and
// triangle counts) take exactly `vertices` vertices and `triangles` triangles, each count
// a whole number >= 0: then a set of shapes reads no vertex of the next one's.
bool meshes_take(const std::int32_t* kinds, const double* params, std::size_t n,
                 std::size_t vertices, std::size_t triangles);

class Robot {
 public:
  // Throws std::runtime_error with the parser's message when the text is not a model.
  // mimic: honour <mimic> (a mimic joint follows its primary and takes no q entry of its
  // own); false: every joint its own coordinate (for the URDFs whose mimic Pinocchio refuses).
  static Robot from_urdf_xml(const std::string& xml, bool mimic = true);
  // The text of pinocchio.Model.saveToString(): the one way in for a model built in
  // Python (Arm.from_model), whose C++ object another extension module holds.
  static Robot from_serialized(const std::string& text);

  int nq() const;
  int nv() const;
  std::size_t frame_count() const;
  // Whether fk and jacobian of the frame run the chain kernels (chain.hpp) rather than
  // Pinocchio's algorithms (a joint on the frame's chain of a type they do not cover).
  bool has_chain(std::size_t frame) const;
  std::vector<std::string> frame_names() const;
  std::vector<std::string> joint_names() const;  // joints with a configuration, base to tip
  std::vector<double> lower() const;             // position limits, nq each
  std::vector<double> upper() const;
  std::vector<double> velocity_limit() const;    // nv
  std::vector<double> neutral() const;
  std::vector<std::uint8_t> bounded() const;     // whether each q entry has a limit (nq)
  std::vector<JointRead> joint_reads() const;    // njoints, the universe first

  // out: n x 16 (row-major 4x4 of each frame-to-base transform). fk and jacobian return the
  // first row of q holding a NaN or an infinity, or n when every number is finite.
  std::size_t fk(std::size_t frame, const double* q, std::size_t n, double* out,
                 Cancel* cancel = nullptr) const;
  // out: n x 6 x nv, rows [v; w] in base axes at the frame's origin (LOCAL_WORLD_ALIGNED).
  std::size_t jacobian(std::size_t frame, const double* q, std::size_t n, double* out,
                       Cancel* cancel = nullptr) const;
  // targets: n x (16 or 3); seeds: n x nq (seed_rows == n) or 1 x nq (seed_rows == 1) or
  // nullptr (the neutral configuration, clamped). q_out: n x nq; error_out: n (the weighted
  // error norm at the best q, NaN q_out rows where not OK); iterations_out, attempts_out: n.
  void ik(std::size_t frame, const double* targets, std::size_t n, const double* seeds,
          std::size_t seed_rows, const IKOptions& options, double* q_out, std::int8_t* status_out,
          double* error_out, std::int32_t* iterations_out,
          std::int32_t* attempts_out) const;

  // The model and its tables, for the kernels of this library that take a Robot (the
  // collision Checker); model_impl.hpp defines it.
  const ModelImpl& impl() const { return *impl_; }
  std::uint64_t serial() const;  // unique per model in this process (never 0)

  // The collision geometry kept under `key` (the Python layer's: the mesh folders it was
  // read with), or nullptr. Thread-safe; every copy of this Robot shares the same store.
  std::shared_ptr<const ArmGeometry> geometry(const std::string& key) const;
  // Keeps `shapes` under `key` unless one is kept there already, and returns the one kept
  // (the first wins: checkers built at once on threads share it). Past kMaxGeometries keys
  // it is returned but not kept. Throws std::invalid_argument when the arrays' sizes do
  // not fit together or a joint index is not one of the model's (the values, meshes
  // included, are the Checker's to check).
  std::shared_ptr<const ArmGeometry> keep_geometry(const std::string& key, ArmGeometry shapes) const;
  static constexpr std::size_t kMaxGeometries = 16;

  // The numerical IK's seed bank of a frame: `size` configurations (a function of seed),
  // built on first use and kept (past kMaxBanks banks, built for each call instead).
  // Thread-safe and lock-free; every copy of this Robot shares the same banks. nullptr
  // when cancel stops the building (nothing is kept then).
  std::shared_ptr<const SeedBank> seed_bank(std::size_t frame, std::size_t size, std::uint64_t seed,
                                            Cancel* cancel = nullptr) const;
  static constexpr std::size_t kMaxBanks = 8;

 private:
  // Lock-free, like ModelImpl's chain cache, so that a fork never inherits a held lock:
  // a slot, once filled, is never changed (the entries are freed with the store).
  struct GeometryEntry {
    std::string key;
    std::shared_ptr<const ArmGeometry> shapes;
  };
  struct GeometryStore {
    std::array<std::atomic<const GeometryEntry*>, kMaxGeometries> slots{};
    GeometryStore() {
      for (auto& slot : slots) slot.store(nullptr);
    }
    GeometryStore(const GeometryStore&) = delete;
    GeometryStore& operator=(const GeometryStore&) = delete;
    ~GeometryStore() {
      for (auto& slot : slots) delete slot.load();
    }
  };
  struct BankEntry {
    std::size_t frame, size;
    std::uint64_t seed;
    std::shared_ptr<const SeedBank> bank;
  };
  struct BankStore {  // as GeometryStore: a slot, once filled, is never changed
    std::array<std::atomic<const BankEntry*>, kMaxBanks> slots{};
    BankStore() {
      for (auto& slot : slots) slot.store(nullptr);
    }
    BankStore(const BankStore&) = delete;
    BankStore& operator=(const BankStore&) = delete;
    ~BankStore() {
      for (auto& slot : slots) delete slot.load();
    }
  };
  explicit Robot(std::shared_ptr<const ModelImpl> impl);
  std::shared_ptr<const ModelImpl> impl_;
  std::shared_ptr<GeometryStore> geometry_;  // shared by copies: the arm's, not the handle's
  std::shared_ptr<BankStore> banks_ = std::make_shared<BankStore>();  // the same
};

}  // namespace cukekin::pin

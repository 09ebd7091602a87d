// The Checker: building it from the arrays, its thread pool of Works, its batches.
#include "collision/checker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include <coal/BVH/BVH_model.h>
#include <coal/collision.h>

#include "collision/checker_impl.hpp"
#include "collision/inner.hpp"
#include "collision/shapes.hpp"
#include "common/parallel.hpp"
#include "pinocchio/algorithm/joint-configuration.hpp"
#include "pinocchio/algorithm/kinematics.hpp"
#include "pinocchio/model_impl.hpp"
#include "pinocchio/multibody/data.hpp"
#include "pinocchio/multibody/model.hpp"

namespace cukekin::col {

namespace pn = ::pinocchio;

// The fused kernel's check on itself (CheckerImpl::Work): after this many rows it ran on,
// it sits out the next kFusedPause rows if it left over a quarter of them open (proven
// neither free nor colliding: then it costs more than it saves; benchmarks/
// bench_collision.py's CollisionFused). The answers never depend on it.
constexpr std::size_t kFusedVerdict = 64, kFusedPause = 1024;

// Witness vertices per arm mesh: a few more checked cost less than one coal call.
constexpr std::size_t kWitnesses = 48;
using coal::CollisionObject;
using coal::Transform3s;

CheckerImpl::Work::Work(const CheckerImpl& c)
    : data(c.model),
      world(c.arm_shapes.size()),
      segments(c.arm_shapes.size()),
      lo(c.arm_shapes.size()),
      hi(c.arm_shapes.size()),
      coarse(c.coarse_first.empty() ? 0 : c.coarse_first.back()),
      fine(c.fine_first.empty() ? 0 : c.fine_first.back()),
      fine_placed(c.arm_shapes.size(), 0),
      witnesses(c.witnesses.size()),
      witnesses_placed(c.arm_shapes.size(), 0),
      bounds_placed(c.arm_shapes.size(), 0) {
  if (c.fused.usable) fused_scratch(c.fused, lanes);
  for (const auto& shape : c.arm_shapes) {
    // The shapes' local boxes were computed once by the Checker: threads only read them.
    objects.push_back(std::make_unique<CollisionObject>(shape, false));
    arm.push_back(objects.back().get());
  }
}

std::unique_ptr<CheckerImpl::Work> CheckerImpl::take() const {
  {
    const std::lock_guard<std::mutex> lock(pool_mutex);
    if (!pool.empty()) {
      std::unique_ptr<Work> w = std::move(pool.back());
      pool.pop_back();
      return w;
    }
  }
  return std::make_unique<Work>(*this);
}

void CheckerImpl::give(std::unique_ptr<Work> w) const {
  const std::lock_guard<std::mutex> lock(pool_mutex);
  pool.push_back(std::move(w));
}

namespace {

// What a tree build on its own thread shares with the constructor that waits for it.
struct TreeBuild {
  std::mutex mutex;
  bool done = false;
  std::unique_ptr<CheckerImpl> abandoned;  // the impl, when the constructor gave up waiting
};

// coal's tree build (a big share of a big cloud's) cannot be polled: it runs on a thread of
// its own while the constructor polls `cancel`. Stopped, the constructor leaves the impl to
// that thread, which frees it once its build is done, and throws Cancelled.
void build_tree(std::unique_ptr<CheckerImpl>& impl, std::vector<CollisionObject*> objects,
                Cancel* cancel) {
  CheckerImpl* c = impl.get();
  if (cancel == nullptr) {
    c->tree.registerObjects(objects);
    c->tree.setup();
    return;
  }
  auto state = std::make_shared<TreeBuild>();
  std::thread builder;
  try {
    builder = std::thread([c, state, objects = std::move(objects)]() mutable {
      c->tree.registerObjects(objects);
      c->tree.setup();
      std::lock_guard<std::mutex> lock(state->mutex);
      state->done = true;
      state->abandoned.reset();  // freed here when the constructor gave up
    });
  } catch (const std::system_error&) {  // no thread to be had: build here, unpolled
    c->tree.registerObjects(objects);
    c->tree.setup();
    return;
  }
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(state->mutex);
      if (state->done) break;
    }
    if (cancel_requested(cancel)) {
      {
        std::lock_guard<std::mutex> lock(state->mutex);
        if (!state->done) state->abandoned = std::move(impl);
      }
      builder.detach();
      throw Cancelled{};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  builder.join();
}

// Balls from rows of x, y, z, radius (Shapes::inner's).
std::vector<Ball> balls_of_rows(const std::vector<double>& rows) {
  std::vector<Ball> balls(rows.size() / 4);
  for (std::size_t i = 0; i < balls.size(); ++i) {
    balls[i].center = Vec3s(rows[4 * i], rows[4 * i + 1], rows[4 * i + 2]);
    balls[i].radius = rows[4 * i + 3];
  }
  return balls;
}

}  // namespace

Checker::Checker(const pin::Robot& robot, const Shapes& arm, const Shapes& scene,
                 const std::int32_t* pairs, std::size_t pair_count, Cancel* cancel)
    : impl_(std::make_unique<CheckerImpl>()) {
  CheckerImpl& c = *impl_;
  c.model = robot.impl().model;  // checked for consistency when the Robot was made
  std::size_t vertex = 0, triangle = 0;
  for (std::size_t g = 0; g < arm.n; ++g) {
    if (cancel_requested(cancel)) throw Cancelled{};
    if (arm.joints[g] < 0 || static_cast<std::size_t>(arm.joints[g]) >= c.model.joints.size())
      throw std::invalid_argument("arm shape joint index out of range");
    const std::size_t first = vertex, first_triangle = triangle;  // a mesh's arrays
    std::vector<std::int32_t> kept;  // a mesh's triangles that coal's BVH holds (make_mesh's)
    if (arm.kinds[g] == SHAPE_MESH) {
      c.arm_shapes.push_back(make_mesh(arm, arm.params + 3 * g, vertex, triangle));
      // Every ball and witness from the triangles coal's BVH holds alone.
      kept = kept_triangles(arm.vertices + 3 * first, arm.triangles + 3 * first_triangle,
                            triangle - first_triangle);
      std::vector<Vec3s> points;
      for (std::size_t k = first; k < vertex; ++k)
        points.emplace_back(arm.vertices[3 * k], arm.vertices[3 * k + 1], arm.vertices[3 * k + 2]);
      c.arm_bounds.push_back(bound_of(SHAPE_MESH, arm.params + 3 * g, &points));
      c.arm_spheres.push_back(spheres_of(SHAPE_MESH, arm.params + 3 * g,
                                         arm.vertices + 3 * first, vertex - first, kept.data(),
                                         kept.size() / 3));
      for (const Vec3s& v : witnesses_of(arm.vertices + 3 * first, vertex - first, kept.data(),
                                         kept.size() / 3, kWitnesses))
        c.witnesses.push_back(v);
      c.arm_inner.push_back(g < arm.inner_count
                                ? balls_of_rows(arm.inner[g])
                                : col::inner_balls(SHAPE_MESH, arm.params + 3 * g,
                                                   arm.vertices + 3 * first, vertex - first,
                                                   kept.data(), kept.size() / 3));
    } else {
      c.arm_shapes.push_back(make_shape(arm.kinds[g], arm.params + 3 * g));
      c.arm_bounds.push_back(bound_of(arm.kinds[g], arm.params + 3 * g, nullptr));
      c.arm_spheres.push_back(spheres_of(arm.kinds[g], arm.params + 3 * g, nullptr, 0, nullptr, 0));
      c.arm_inner.push_back(g < arm.inner_count ? balls_of_rows(arm.inner[g])
                                                : col::inner_balls(arm.kinds[g], arm.params + 3 * g,
                                                                   nullptr, 0, nullptr, 0));
    }

    c.witness_first.push_back(c.witnesses.size());
    c.arm_solids.push_back(scene_shape(arm.kinds[g], arm.params + 3 * g,
                                       coal::Matrix3s::Identity(), Vec3s::Zero(),
                                       c.arm_bounds.back(), Vec3s::Zero(), Vec3s::Zero()));
    c.arm_meshes.push_back(arm.kinds[g] == SHAPE_MESH ? 1 : 0);
    c.arm_hulls.push_back(arm.kinds[g] == SHAPE_MESH ? hull_of(*c.arm_shapes.back()) : nullptr);
    c.arm_deep.push_back(arm.kinds[g] == SHAPE_MESH
                             ? deep_hull_of(c.arm_hulls.back().get(), arm.vertices + 3 * first,
                                            vertex - first, kept.data(), kept.size() / 3,
                                            c.arm_inner.back())
                             : DeepHull{});
    c.arm_shapes.back()->computeLocalAABB();
    const coal::AABB& local = c.arm_shapes.back()->aabb_local;
    c.box_center.push_back(local.center());
    c.box_half.push_back(0.5 * (local.max_ - local.min_) + Vec3s::Constant(1e-9));
    c.arm_placements.push_back(placement(arm.placements + 12 * g));
    c.arm_joints.push_back(static_cast<pn::JointIndex>(arm.joints[g]));
  }
  c.witness_first.insert(c.witness_first.begin(), 0);
  // Where shape g's balls start in a Work's arrays (the last entries: the totals).
  c.coarse_first.assign(arm.n + 1, 0);
  c.fine_first.assign(arm.n + 1, 0);
  for (std::size_t g = 0; g < arm.n; ++g) {  // prefix sums
    c.coarse_first[g + 1] = c.coarse_first[g] + c.arm_spheres[g].coarse.size();
    c.fine_first[g + 1] = c.fine_first[g] + c.arm_spheres[g].fine.size();
  }
  std::vector<CollisionObject*> objects;
  objects.reserve(scene.n);
  // Identical shapes (the balls of a point cloud) share one geometry.
  std::shared_ptr<coal::CollisionGeometry> last;
  double last_params[3] = {0, 0, 0};
  std::int32_t last_kind = -1;
  for (std::size_t k = 0; k < scene.n; ++k) {
    if (k % 1024 == 0 && cancel_requested(cancel)) throw Cancelled{};
    const double* p = scene.params + 3 * k;
    const std::vector<Vec3s>* points = nullptr;
    if (scene.kinds[k] == SHAPE_MESH) {  // the next vertices and triangles after the arm's
      last = make_mesh(scene, p, vertex, triangle);
      last_kind = -1;  // meshes of the same sizes differ: none is shared
      points = static_cast<const coal::BVHModelBase&>(*last).vertices.get();
    } else if (!(last && last_kind == scene.kinds[k] && std::equal(p, p + 3, last_params))) {
      last = make_shape(scene.kinds[k], p);
      last_kind = scene.kinds[k];
      std::copy(p, p + 3, last_params);
    }
    const Transform3s where = placement(scene.placements + 12 * k);
    c.scene_bounds.push_back(bound_of(scene.kinds[k], p, points));
    c.scene_segments.push_back(
        place_bound(c.scene_bounds.back(), where.getRotation(), where.getTranslation()));
    auto object = std::make_unique<CollisionObject>(last, where);
    object->computeAABB();
    c.scene_shapes.push_back(scene_shape(scene.kinds[k], p, where.getRotation(),
                                         where.getTranslation(), c.scene_bounds.back(),
                                         object->getAABB().min_, object->getAABB().max_));
    object->setUserData(reinterpret_cast<void*>(static_cast<std::uintptr_t>(k + 1)));
    objects.push_back(object.get());
    c.scene.push_back(std::move(object));
  }
  if (cancel_requested(cancel)) throw Cancelled{};
  if (!objects.empty()) build_tree(impl_, std::move(objects), cancel);
  c.pairs = self_pairs(pairs, pair_count, arm.n);
  c.fused = fused_of(c);
}

static_assert(pin::ArmGeometry::kMeshKind == SHAPE_MESH, "one mesh code");

namespace {

// The inner balls of the Robot's links (rows x, y, z, radius per shape), computed by the
// first Checker of the arm that asks and kept with its geometry: the search (a grid of
// candidates against a mesh's triangles) is the slowest part of building a Checker on an
// arm with meshes, and its answer depends on the links' shapes alone.
// None kept: the Checker computes each shape's (after checking it, make_mesh).
const std::vector<std::vector<double>> kNoInner;

const std::vector<std::vector<double>>& links_inner(const pin::ArmGeometry& links) {
  std::atomic<const std::vector<std::vector<double>>*>& slot = links.derived->inner;
  if (const auto* kept = slot.load(std::memory_order_acquire)) return *kept;
  // keep_geometry checked the counts (meshes_take), not the values: a triangle naming a
  // vertex outside its mesh would be read by the search. Such a geometry keeps nothing,
  // and the Checker refuses it.
  std::size_t triangle = 0;
  for (std::size_t g = 0; g < links.size(); ++g) {
    if (links.kinds[g] != SHAPE_MESH) continue;
    const double* p = links.params.data() + 3 * g;
    if (!(p[0] >= 3 && p[1] >= 1)) return kNoInner;  // make_mesh's refusal
    const auto nv = static_cast<std::size_t>(p[0]), nt = static_cast<std::size_t>(p[1]);
    for (std::size_t k = 3 * triangle; k < 3 * (triangle + nt); ++k)
      if (links.triangles[k] < 0 || static_cast<std::size_t>(links.triangles[k]) >= nv)
        return kNoInner;
    triangle += nt;
  }
  auto mine = std::make_unique<std::vector<std::vector<double>>>();
  std::size_t vertex = 0;
  triangle = 0;
  for (std::size_t g = 0; g < links.size(); ++g) {
    const double* p = links.params.data() + 3 * g;
    std::vector<Ball> balls;
    if (links.kinds[g] == SHAPE_MESH) {
      const auto nv = static_cast<std::size_t>(p[0]), nt = static_cast<std::size_t>(p[1]);
      // make_mesh's triangles (none of positive area: the Checker refuses the mesh).
      std::vector<std::int32_t> kept;
      try {
        kept = kept_triangles(links.vertices.data() + 3 * vertex,
                              links.triangles.data() + 3 * triangle, nt);
      } catch (const std::invalid_argument&) {
        return kNoInner;
      }
      balls = col::inner_balls(SHAPE_MESH, p, links.vertices.data() + 3 * vertex, nv,
                               kept.data(), kept.size() / 3);
      vertex += nv;
      triangle += nt;
    } else {
      balls = col::inner_balls(links.kinds[g], p, nullptr, 0, nullptr, 0);
    }
    std::vector<double>& rows = mine->emplace_back();
    for (const Ball& b : balls)
      rows.insert(rows.end(), {b.center[0], b.center[1], b.center[2], b.radius});
  }
  const std::vector<std::vector<double>>* expected = nullptr;
  if (slot.compare_exchange_strong(expected, mine.get(), std::memory_order_acq_rel))
    return *mine.release();  // owned by the geometry now
  return *expected;  // another Checker kept its own first: the same values
}

}  // namespace

// The arrays the first constructor reads: the arm's shapes (the Robot's links, then the
// tool's) and, after their meshes' vertices and triangles, the scene's.
struct Checker::Joined {
  std::vector<std::int32_t> kinds, joints, triangles;
  std::vector<double> params, placements, vertices;
  Shapes arm, scene;

  Joined(const pin::Robot& robot, const pin::ArmGeometry& links, const Shapes& tool,
         const Shapes& scene_in) {
    if (links.serial != robot.serial())
      throw std::invalid_argument("the arm geometry was kept by another robot's model");
    if (!pin::meshes_take(tool.kinds, tool.params, tool.n, tool.vertex_count, tool.triangle_count))
      throw std::invalid_argument(
          "tool: the mesh shapes' vertex and triangle counts are not the arrays' sizes");
    kinds = links.kinds;
    kinds.insert(kinds.end(), tool.kinds, tool.kinds + tool.n);
    joints = links.joints;
    joints.insert(joints.end(), tool.joints, tool.joints + tool.n);
    params = links.params;
    params.insert(params.end(), tool.params, tool.params + 3 * tool.n);
    placements = links.placements;
    placements.insert(placements.end(), tool.placements, tool.placements + 12 * tool.n);
    vertices = links.vertices;
    vertices.insert(vertices.end(), tool.vertices, tool.vertices + 3 * tool.vertex_count);
    vertices.insert(vertices.end(), scene_in.vertices, scene_in.vertices + 3 * scene_in.vertex_count);
    triangles = links.triangles;
    triangles.insert(triangles.end(), tool.triangles, tool.triangles + 3 * tool.triangle_count);
    triangles.insert(triangles.end(), scene_in.triangles,
                     scene_in.triangles + 3 * scene_in.triangle_count);
    arm.n = kinds.size();
    arm.kinds = kinds.data();
    arm.params = params.data();
    arm.placements = placements.data();
    arm.joints = joints.data();
    const std::vector<std::vector<double>>& inner = links_inner(links);
    arm.inner = inner.data();
    arm.inner_count = inner.size();
    scene = scene_in;
    for (Shapes* s : {&arm, &scene}) {  // the scene's meshes take the ones after the arm's
      s->vertices = vertices.data();
      s->vertex_count = vertices.size() / 3;
      s->triangles = triangles.data();
      s->triangle_count = triangles.size() / 3;
    }
  }
  Joined(const Joined&) = delete;
  Joined& operator=(const Joined&) = delete;
};

Checker::Checker(const pin::Robot& robot, const pin::ArmGeometry& links, const Shapes& tool,
                 const Shapes& scene, const std::int32_t* pairs, std::size_t pair_count,
                 Cancel* cancel)
    : Checker(robot, Joined(robot, links, tool, scene), pairs, pair_count, cancel) {}

Checker::Checker(const pin::Robot& robot, const Joined& joined, const std::int32_t* pairs,
                 std::size_t pair_count, Cancel* cancel)
    : Checker(robot, joined.arm, joined.scene, pairs, pair_count, cancel) {}

Checker::~Checker() = default;
Checker::Checker(Checker&&) noexcept = default;

int Checker::nq() const { return impl_->model.nq; }
std::size_t Checker::arm_count() const { return impl_->arm_shapes.size(); }
std::size_t Checker::scene_count() const { return impl_->scene.size(); }
std::size_t Checker::pair_count() const { return impl_->pairs.size(); }
bool Checker::fused() const { return impl_->fused.usable; }
void Checker::fused_verdicts(const double* q, std::size_t n, double margin, bool self,
                             std::uint8_t* out) const {
  const CheckerImpl& c = *impl_;
  if (!c.fused.usable) {
    std::fill(out, out + n, kFusedOpen);
    return;
  }
  const auto nq = static_cast<std::size_t>(c.model.nq);
  std::unique_ptr<CheckerImpl::Work> work = c.take();
  for (std::size_t lo = 0; lo < n; lo += kLanes)
    fused_block(c.fused, work->lanes, q + lo * nq, std::min(kLanes, n - lo), margin, self,
                nullptr, out + lo);
  c.give(std::move(work));
}

bool Checker::meshes() const {
  const CheckerImpl& c = *impl_;
  if (std::any_of(c.arm_meshes.begin(), c.arm_meshes.end(), [](std::int32_t m) { return m != 0; }))
    return true;
  return std::any_of(c.scene_shapes.begin(), c.scene_shapes.end(),
                     [](const SceneShape& s) { return s.kind == SHAPE_MESH; });
}

// A row costs from ~1 us to ~1 ms (meshes near each other): the rows ask `cancel` one by
// one, so that a chunk of slow rows stops within the poll interval too.
void Checker::free(const double* q, std::size_t n, double margin, bool self, std::uint8_t* out,
                   Cancel* cancel, const double* extra, const std::int32_t* skip,
                   Prune prune) const {
  const CheckerImpl& c = *impl_;
  const auto nq = static_cast<std::size_t>(c.model.nq);
  const std::size_t width = c.arm_shapes.size() + c.pairs.size();
  parallel_for(
      n, 128,  // ~3 us a row: threads pay from ~100 rows
      [&](std::size_t lo, std::size_t hi) {
        std::unique_ptr<CheckerImpl::Work> work = c.take();
        if (skip == nullptr && (prune == Prune::spheres || prune == Prune::fused) &&
            c.fused.usable) {
          for (std::size_t i = lo; i < hi && !cancel_requested(cancel); i += kLanes)
            c.free_rows(*work, q + i * nq, std::min(kLanes, hi - i), margin, self,
                        extra == nullptr ? nullptr : extra + i * width, out + i, false,
                        prune == Prune::fused);
        } else {
          const Prune rows =
              prune == Prune::unfused || prune == Prune::fused ? Prune::spheres : prune;
          for (std::size_t i = lo; i < hi && !cancel_requested(cancel); ++i)
            out[i] = c.free_one(*work, q + i * nq, margin, self,
                                extra == nullptr ? nullptr : extra + i * width,
                                skip == nullptr ? nullptr : skip + 2 * i, rows);
        }
        c.give(std::move(work));
      },
      cancel);
}

std::size_t CheckerImpl::free_rows(Work& w, const double* q, std::size_t n, double margin,
                                   bool self, const double* extra, std::uint8_t* out,
                                   bool stop, bool always, Cancel* cancel) const {
  const auto nq = static_cast<std::size_t>(model.nq);
  const std::size_t width = arm_shapes.size() + pairs.size();
  std::size_t first = n;
  for (std::size_t lo = 0; lo < n; lo += kLanes) {
    if (cancel_requested(cancel)) return n;
    const std::size_t count = std::min(kLanes, n - lo);
    const double* rows = q + lo * nq;
    const double* margins = extra == nullptr ? nullptr : extra + lo * width;
    if (w.fused_off > 0 && !always) {  // sitting out: every row to the exact path
      w.fused_off -= std::min(w.fused_off, count);
      std::fill(w.verdict, w.verdict + count, kFusedOpen);
      std::fill(w.lanes.open_count, w.lanes.open_count + count, kOpenAll);
    } else {
      // Each open row's undecided pairs are listed (the exact path then checks those alone):
      // a single row's by its kernel, a block's open rows by the second pass, which runs each
      // as a block of one (fused_block).
      w.fused_open += fused_block(fused, w.lanes, rows, count, margin, self, margins, w.verdict,
                                  stop, true);
      w.fused_rows += count;
      if (w.fused_rows >= kFusedVerdict) {  // open over a quarter: sit out a while
        if (4 * w.fused_open > w.fused_rows) w.fused_off = kFusedPause;
        w.fused_rows = w.fused_open = 0;
      }
    }
    for (std::size_t l = 0; l < count; ++l) {
      bool free = w.verdict[l] == kFusedFree;
      if (w.verdict[l] == kFusedOpen) {
        // Only the pairs the kernel left open, where it listed them.
        const double* row_margins = margins == nullptr ? nullptr : margins + l * width;
        const std::uint32_t listed = w.lanes.open_count[l];
        free = listed == kOpenAll
                   ? free_one(w, rows + l * nq, margin, self, row_margins, nullptr, Prune::spheres)
                   : free_listed(w, rows + l * nq, margin, self, row_margins,
                                 w.lanes.open_codes.data() + l * w.lanes.open_cap, listed);
      }
      if (out != nullptr) out[lo + l] = free ? 1 : 0;
      if (!free && first == n) {
        first = lo + l;
        if (stop) return first;
      }
    }
  }
  return first;
}

void Checker::self_hits(const double* q, std::size_t n, std::uint8_t* out, Cancel* cancel) const {
  const CheckerImpl& c = *impl_;
  const auto nq = static_cast<std::size_t>(c.model.nq);
  const std::size_t count = c.pairs.size();
  const coal::CollisionRequest request = yes_no_request();  // no margin, nothing pruned
  parallel_for(
      n, 16,  // every pair through coal: ~10-100 us a row
      [&](std::size_t lo, std::size_t hi) {
        std::unique_ptr<CheckerImpl::Work> work = c.take();
        for (std::size_t i = lo; i < hi && !cancel_requested(cancel); ++i) {
          c.place(*work, q + i * nq, true);
          for (std::size_t p = 0; p < count; ++p) {
            const auto [a, b] = c.pairs[p];
            out[i * count + p] = collides(work->arm[a], work->arm[b], request) ? 1 : 0;
          }
        }
        c.give(std::move(work));
      },
      cancel);
}

bool Checker::free_one(const double* q, double margin, bool self, const double* extra) const {
  const CheckerImpl& c = *impl_;
  std::unique_ptr<CheckerImpl::Work> work = c.take();
  const bool free = c.fused.usable
                        ? c.free_rows(*work, q, 1, margin, self, extra, nullptr, true) == 1
                        : c.free_one(*work, q, margin, self, extra, nullptr, Prune::spheres);
  c.give(std::move(work));
  return free;
}

std::size_t Checker::first_not_free(const double* q, std::size_t n, double margin, bool self,
                                    const double* extra, Cancel* cancel) const {
  const CheckerImpl& c = *impl_;
  const auto nq = static_cast<std::size_t>(c.model.nq);
  const std::size_t width = c.arm_shapes.size() + c.pairs.size();
  std::unique_ptr<CheckerImpl::Work> work = c.take();
  std::size_t i = 0;
  if (c.fused.usable) {
    i = c.free_rows(*work, q, n, margin, self, extra, nullptr, true, false, cancel);
  } else {
    for (; i < n && !cancel_requested(cancel); ++i)
      if (!c.free_one(*work, q + i * nq, margin, self,
                      extra == nullptr ? nullptr : extra + i * width, nullptr, Prune::spheres))
        break;
  }
  c.give(std::move(work));
  return i;
}

std::vector<double> Checker::balls(std::size_t g, bool fine) const {
  const SphereModel& m = impl_->arm_spheres.at(g);
  std::vector<double> out;
  for (const Ball& b : fine ? m.fine : m.coarse)
    out.insert(out.end(), {b.center[0], b.center[1], b.center[2], b.radius});
  return out;
}

std::vector<double> Checker::leaf_balls(std::size_t g) const {
  std::vector<double> out;
  for (const Ball& b : impl_->arm_spheres.at(g).leaf)
    out.insert(out.end(), {b.center[0], b.center[1], b.center[2], b.radius});
  return out;
}

std::vector<std::uint32_t> Checker::leaf_groups(std::size_t g) const {
  return impl_->arm_spheres.at(g).leaf_first;
}

std::vector<double> Checker::inner_balls(std::size_t g) const {
  std::vector<double> out;
  for (const Ball& b : impl_->arm_inner.at(g))
    out.insert(out.end(), {b.center[0], b.center[1], b.center[2], b.radius});
  return out;
}

std::vector<double> Checker::deep_hull(std::size_t g) const {
  const DeepHull& deep = impl_->arm_deep.at(g);
  std::vector<double> out;
  for (std::size_t k = 0; k < deep.normals.size(); ++k) {
    const Vec3s& n = deep.normals[k];
    out.insert(out.end(), {n[0], n[1], n[2], deep.offsets[k]});
  }
  return out;
}

std::vector<std::uint32_t> Checker::ball_groups(std::size_t g) const {
  return impl_->arm_spheres.at(g).first;
}

void Checker::clearance(const double* q, std::size_t n, bool self, double* distance,
                        std::int32_t* arm, std::int32_t* other, Cancel* cancel) const {
  const CheckerImpl& c = *impl_;
  const auto nq = static_cast<std::size_t>(c.model.nq);
  parallel_for(
      n, 16,  // ~30 us a row
      [&](std::size_t lo, std::size_t hi) {
        std::unique_ptr<CheckerImpl::Work> work = c.take();
        for (std::size_t i = lo; i < hi && !cancel_requested(cancel); ++i)
          c.clearance_one(*work, q + i * nq, self, distance + i, arm + i, other + i);
        c.give(std::move(work));
      },
      cancel);
}

}  // namespace cukekin::col

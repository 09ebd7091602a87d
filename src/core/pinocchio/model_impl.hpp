// What the kernels need of a Pinocchio model (private to src/core/pinocchio/).
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pinocchio/algorithm/joint-configuration.hpp"
#include "pinocchio/chain.hpp"
#include "pinocchio/multibody/model.hpp"

namespace cukekin::pin {

namespace pn = ::pinocchio;
using Eigen::Index;
using Eigen::VectorXd;

// The chain that carries a frame (chain.hpp), or nullptr when a joint on it is of a type
// the chain kernels do not cover (chain_of.cpp). The model must be consistent.
std::unique_ptr<const Chain> chain_of(const pn::Model& model, pn::FrameIndex frame);

// Why the model's indices do not fit together (a joint's idx_q / idx_v outside nq / nv, a
// parent or support entry that is no joint, a frame's parent joint or frame out of range,
// tables of other lengths than njoints), or "" when they do. Every index a kernel follows
// is checked here once, so that an edited pinocchio.Model is refused instead of read out
// of bounds (chain_of.cpp).
std::string model_inconsistency(const pn::Model& model);

struct ModelImpl {
  pn::Model model;
  VectorXd lower, upper, neutral;
  std::vector<std::uint8_t> bounded;
  std::vector<Index> v_to_q;  // q index of each 1-dof bounded joint's velocity, else -1
  std::uint64_t serial;       // unique per model in this process (never 0)

  // Throws std::invalid_argument (model_inconsistency's reason) for an inconsistent model.
  explicit ModelImpl(pn::Model m) : model(std::move(m)), serial(next_serial()) {
    if (const std::string why = model_inconsistency(model); !why.empty())
      throw std::invalid_argument(why);
    lower = model.lowerPositionLimit;
    upper = model.upperPositionLimit;
    neutral = pn::neutral(model);
    bounded.assign(static_cast<std::size_t>(model.nq), 0);
    const auto& has = model.hasConfigurationLimit();
    for (Index i = 0; i < model.nq; ++i) {
      const bool limited = static_cast<std::size_t>(i) < has.size() && has[static_cast<std::size_t>(i)] &&
                           std::isfinite(lower[i]) && std::isfinite(upper[i]) && lower[i] <= upper[i];
      bounded[static_cast<std::size_t>(i)] = limited ? 1 : 0;
    }
    v_to_q.assign(static_cast<std::size_t>(model.nv), -1);
    for (std::size_t j = 1; j < model.joints.size(); ++j) {
      const auto& joint = model.joints[j];
      if (joint.nq() == 1 && joint.nv() == 1 && bounded[static_cast<std::size_t>(joint.idx_q())])
        v_to_q[static_cast<std::size_t>(joint.idx_v())] = joint.idx_q();
    }
    chain_cache_ = std::make_unique<std::atomic<const Chain*>[]>(model.frames.size());
    for (std::size_t f = 0; f < model.frames.size(); ++f) chain_cache_[f].store(nullptr);
  }
  ModelImpl(const ModelImpl&) = delete;
  ModelImpl& operator=(const ModelImpl&) = delete;
  ~ModelImpl() {
    for (std::size_t f = 0; f < model.frames.size(); ++f) {
      const Chain* chain = chain_cache_[f].load();
      if (chain != nullptr && chain != no_chain()) delete chain;
    }
  }

  // The chain of a frame (nullptr: Pinocchio's algorithms serve it), built on its first use
  // and kept: memory grows with the frames used (usually one, the tool's), not with every
  // frame times its depth. Lock-free (a thread that loses the race drops its copy), so a
  // fork never inherits a held lock. Throws std::out_of_range for a frame past the last.
  const Chain* chain(std::size_t frame) const {
    if (frame >= model.frames.size()) throw std::out_of_range("frame index out of range");
    const Chain* cached = chain_cache_[frame].load(std::memory_order_acquire);
    if (cached == nullptr) {
      std::unique_ptr<const Chain> built = chain_of(model, static_cast<pn::FrameIndex>(frame));
      const Chain* mine = built ? built.get() : no_chain();
      if (chain_cache_[frame].compare_exchange_strong(cached, mine, std::memory_order_acq_rel)) {
        built.release();  // owned by the cache now
        cached = mine;
      }  // else another thread stored first: `cached` holds its chain, ours is freed
    }
    return cached == no_chain() ? nullptr : cached;
  }

  static std::uint64_t next_serial() {
    static std::atomic<std::uint64_t> counter{0};
    return ++counter;
  }

  void clamp(VectorXd& q) const {
    for (Index i = 0; i < q.size(); ++i)
      if (bounded[static_cast<std::size_t>(i)]) q[i] = std::min(upper[i], std::max(lower[i], q[i]));
  }

 private:
  static const Chain* no_chain() {  // the cache's mark of "built: no chain kernel"
    static const Chain mark;
    return &mark;
  }
  std::unique_ptr<std::atomic<const Chain*>[]> chain_cache_;
};

}  // namespace cukekin::pin

// What the kernels need of a Pinocchio model (private to src/core/pinocchio/).
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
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
// the chain kernels do not cover (chain_of.cpp).
std::unique_ptr<const Chain> chain_of(const pn::Model& model, pn::FrameIndex frame);

struct ModelImpl {
  pn::Model model;
  VectorXd lower, upper, neutral;
  std::vector<std::uint8_t> bounded;
  std::vector<Index> v_to_q;  // q index of each 1-dof bounded joint's velocity, else -1
  std::uint64_t serial;       // unique per model in this process (never 0)
  // Per frame, built once with the model (a few hundred bytes per joint): read-only after.
  std::vector<std::unique_ptr<const Chain>> chains;

  explicit ModelImpl(pn::Model m) : model(std::move(m)), serial(next_serial()) {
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
    for (std::size_t f = 0; f < model.frames.size(); ++f) chains.push_back(chain_of(model, f));
  }

  static std::uint64_t next_serial() {
    static std::atomic<std::uint64_t> counter{0};
    return ++counter;
  }

  void clamp(VectorXd& q) const {
    for (Index i = 0; i < q.size(); ++i)
      if (bounded[static_cast<std::size_t>(i)]) q[i] = std::min(upper[i], std::max(lower[i], q[i]));
  }
};

}  // namespace cukekin::pin

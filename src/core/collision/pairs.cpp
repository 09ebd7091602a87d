// The arm's self pairs, checked once by the Checker.
#include <stdexcept>

#include "collision/checker_impl.hpp"

namespace cukekin::col {

std::vector<std::pair<std::size_t, std::size_t>> self_pairs(const std::int32_t* pairs,
                                                            std::size_t count,
                                                            std::size_t arm_count) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  out.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const std::int32_t a = pairs[2 * k], b = pairs[2 * k + 1];
    if (a < 0 || b < 0 || static_cast<std::size_t>(a) >= arm_count ||
        static_cast<std::size_t>(b) >= arm_count || a == b)
      throw std::invalid_argument("self pair index out of range");
    out.emplace_back(static_cast<std::size_t>(a), static_cast<std::size_t>(b));
  }
  return out;
}

}  // namespace cukekin::col

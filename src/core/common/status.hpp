// The one set of per-row IK status codes of the core, for every solver (the closed form
// of ik/ and the numerical IK of pinocchio/). The bindings export them (_core.ik.STATUS_<NAME>)
// and cukekin.IKStatus reads its values from there: nothing else defines them.
#pragma once

#include <cstdint>

namespace cukekin {

enum Status : std::int8_t {
  OK = 0,            // reached, inside the joint limits
  SINGULAR = 1,      // reached on a singular set (a free joint taken from q_near or 0)
  OUT_OF_REACH = 2,  // no configuration reaches the target (or the numerical budget ran out)
  JOINT_LIMIT = 3,   // solutions exist, but every one has a joint outside its limits
  NON_FINITE = 4,    // the target holds NaN or an infinity
};

// The names, in code order (index = code): what the bindings export.
inline constexpr const char* kStatusNames[] = {"OK", "SINGULAR", "OUT_OF_REACH", "JOINT_LIMIT",
                                               "NON_FINITE"};
inline constexpr int kStatusCount = 5;

}  // namespace cukekin

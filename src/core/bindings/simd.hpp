// The SIMD path of a module, chosen when it is imported (common/simd.hpp) and read back
// by cukekin/_simd.py. The one extension module (bindings/core.cpp) calls add_simd(m).
#pragma once

#include <nanobind/nanobind.h>

#include "common/simd.hpp"

namespace cukekin::bindings {

inline void add_simd(nanobind::module_& m) {
  simd::level();  // read CUKEKIN_SIMD now, once, at import
  m.def(
      "simd_path", [] { return simd::name(simd::level()); },
      "The SIMD path the compiled kernels run: 'avx512', 'avx2' or 'scalar'.");
  m.def(
      "simd_cpu", [] { return simd::name(simd::cpu_level()); },
      "The widest SIMD path this CPU supports.");
}

}  // namespace cukekin::bindings

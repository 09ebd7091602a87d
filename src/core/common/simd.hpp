// Run-time SIMD dispatch for every kernel of the core.
//
// A kernel written with CUKEKIN_DISPATCH(name, (params), (args)) { body } is compiled
// three times: for AVX-512F, for AVX2 and for baseline x86-64 (SSE2). Which one runs
// is decided once, when the extension module cukekin._core is imported (simd::level()):
//
//   CUKEKIN_SIMD=auto (or unset)   the widest the CPU and the OS support
//   CUKEKIN_SIMD=avx512|avx2       that width, or the widest below it the CPU has
//   CUKEKIN_SIMD=scalar            the baseline build
//
// so the wheel stays portable (nothing is built with -march=native) and the paths an
// AVX2-only or an older computer runs can be tested on a newer one. The Python layer
// (cukekin/_simd.py) refuses a value outside that list at import. All three builds
// compute the same IEEE operations in the same order (the kernels are compiled with
// -ffp-contract=off), so their results are identical bit for bit.
// Elsewhere than GCC on x86-64 Linux (or with -DCUKEKIN_NO_CLONES) a kernel is
// compiled once and level() is kScalar.
#pragma once

#include <strings.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>

#if defined(__GNUC__)
#define CUKEKIN_INLINE inline __attribute__((always_inline))
#else
#define CUKEKIN_INLINE inline
#endif

namespace cukekin::simd {

enum Level : int { kScalar = 0, kAvx2 = 1, kAvx512 = 2 };

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(CUKEKIN_NO_CLONES)
#define CUKEKIN_HAS_DISPATCH 1
#endif

// The widest path this CPU (and the OS's saved register state) supports.
inline int cpu_level() {
#ifdef CUKEKIN_HAS_DISPATCH
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return kAvx512;
  if (__builtin_cpu_supports("avx2")) return kAvx2;
#endif
  return kScalar;
}

// The path asked for by CUKEKIN_SIMD, read as cukekin/_simd.py reads it (the ASCII blanks
// " \t\n\r\f\v" around it and case ignored); kAvx512 (capped below) for auto or unset.
// Any other value never gets here: `import cukekin` refuses it before a module loads.
inline bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

inline int requested_level() {
  const char* env = std::getenv("CUKEKIN_SIMD");
  if (env == nullptr) return kAvx512;
  while (is_blank(*env)) ++env;
  std::size_t n = std::strlen(env);
  while (n > 0 && is_blank(env[n - 1])) --n;
  const auto is = [env, n](const char* word) {
    return std::strlen(word) == n && strncasecmp(env, word, n) == 0;
  };
  if (is("scalar")) return kScalar;
  if (is("avx2")) return kAvx2;
  return kAvx512;
}

// The path the kernels run: read once (the first call; the bindings call it when the
// module is imported), never above what the CPU has.
inline int level() {
  static const int chosen = [] {
    const int cpu = cpu_level(), asked = requested_level();
    return asked < cpu ? asked : cpu;
  }();
  return chosen;
}

inline const char* name(int l) {
  return l == kAvx512 ? "avx512" : l == kAvx2 ? "avx2" : "scalar";
}

}  // namespace cukekin::simd

#ifdef CUKEKIN_HAS_DISPATCH
// Declares `type name params` and its three builds; the braces that follow the macro
// are the body, inlined into each build. CUKEKIN_DISPATCH is the void form.
#define CUKEKIN_DISPATCH_RETURNING(type, name, params, args)                              \
  static CUKEKIN_INLINE type name##_body params;                                           \
  __attribute__((target("avx512f"))) static type name##_avx512 params {                    \
    return name##_body args;                                                               \
  }                                                                                        \
  __attribute__((target("avx2"))) static type name##_avx2 params { return name##_body args; } \
  static type name##_scalar params { return name##_body args; }                            \
  type name params {                                                                       \
    switch (::cukekin::simd::level()) {                                                    \
      case ::cukekin::simd::kAvx512:                                                       \
        return name##_avx512 args;                                                         \
      case ::cukekin::simd::kAvx2:                                                         \
        return name##_avx2 args;                                                           \
      default:                                                                             \
        return name##_scalar args;                                                         \
    }                                                                                      \
  }                                                                                        \
  static CUKEKIN_INLINE type name##_body params
#else
#define CUKEKIN_DISPATCH_RETURNING(type, name, params, args) type name params
#endif
#define CUKEKIN_DISPATCH(name, params, args) CUKEKIN_DISPATCH_RETURNING(void, name, params, args)

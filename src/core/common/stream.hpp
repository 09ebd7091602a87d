// Writing a kernel's finished block into a large output.
//
// Outputs far larger than the caches are written with non-temporal (streaming)
// stores where the destination is 16-byte aligned: the cache lines are not read
// before they are overwritten (no read-for-ownership), which halves the memory
// traffic of a write-only output, as numpy's fill does. Small outputs, which the
// caller reads next, take ordinary stores. The values are the same either way.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "common/simd.hpp"

namespace cukekin {

// Outputs of at least this many bytes are streamed (about the last-level cache).
constexpr std::size_t kStreamBytes = std::size_t{8} << 20;

CUKEKIN_INLINE void put(double* dst, const double* src, std::size_t n, bool stream) {
#if defined(__SSE2__)
  if (stream && (reinterpret_cast<std::uintptr_t>(dst) & 15u) == 0 &&
      (reinterpret_cast<std::uintptr_t>(src) & 15u) == 0) {
    std::size_t i = 0;
    for (; i + 2 <= n; i += 2) _mm_stream_pd(dst + i, _mm_load_pd(src + i));
    if (i < n) dst[i] = src[i];
    return;
  }
#endif
  std::memcpy(dst, src, n * sizeof(double));
}

CUKEKIN_INLINE void put(float* dst, const float* src, std::size_t n, bool stream) {
#if defined(__SSE2__)
  if (stream && (reinterpret_cast<std::uintptr_t>(dst) & 15u) == 0 &&
      (reinterpret_cast<std::uintptr_t>(src) & 15u) == 0) {
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) _mm_stream_ps(dst + i, _mm_load_ps(src + i));
    for (; i < n; ++i) dst[i] = src[i];
    return;
  }
#endif
  std::memcpy(dst, src, n * sizeof(float));
}

// Orders the streamed stores before the thread reports its piece done.
CUKEKIN_INLINE void stream_fence(bool stream) {
#if defined(__SSE2__)
  if (stream) _mm_sfence();
#else
  (void)stream;
#endif
}

}  // namespace cukekin

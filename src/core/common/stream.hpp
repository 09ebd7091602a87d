// Writing a kernel's finished block into a large output.
//
// Outputs far larger than the caches are written with non-temporal (streaming) stores
// where the destination is 16-byte aligned and its memory has been written before: the
// cache lines are not read before they are overwritten (no read-for-ownership), which
// halves the memory traffic of a write-only output. An output whose pages have never
// been touched (a fresh np.empty) takes ordinary stores instead: the page fault's zeroing
// leaves the page's lines in the caches, ordinary stores overwrite them there, and
// streaming stores would first evict them (dirty), so that the page would be written to
// memory twice (stream_into decides). Small outputs, which the caller reads next, take
// ordinary stores. The values are the same either way.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include <sys/mman.h>
#include <unistd.h>

#include "common/simd.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(CUKEKIN_HAS_DISPATCH)
#include <immintrin.h>
#endif

namespace cukekin {

// Outputs of at least this many bytes are streamed (about the last-level cache).
constexpr std::size_t kStreamBytes = std::size_t{8} << 20;

#if defined(CUKEKIN_HAS_DISPATCH)
// put's streaming form on the AVX-512 path: whole cache lines with one 64-byte
// non-temporal store each (a 16-byte one per 16 bytes before dst reaches a line and after
// its last whole line), so that a line is written by one store, not four. dst and src
// 16-byte aligned; src also 64-byte aligned where dst is.
__attribute__((target("avx512f"))) inline void put_lines(double* dst, const double* src,
                                                         std::size_t n) {
  std::size_t i = 0;
  for (; i + 2 <= n && (reinterpret_cast<std::uintptr_t>(dst + i) & 63u) != 0; i += 2)
    _mm_stream_pd(dst + i, _mm_loadu_pd(src + i));
  for (; i + 8 <= n; i += 8) _mm512_stream_pd(dst + i, _mm512_loadu_pd(src + i));
  for (; i + 2 <= n; i += 2) _mm_stream_pd(dst + i, _mm_loadu_pd(src + i));
  if (i < n) dst[i] = src[i];
}
#endif

CUKEKIN_INLINE void put(double* dst, const double* src, std::size_t n, bool stream) {
#if defined(__SSE2__)
  if (stream && (reinterpret_cast<std::uintptr_t>(dst) & 15u) == 0 &&
      (reinterpret_cast<std::uintptr_t>(src) & 15u) == 0) {
#if defined(CUKEKIN_HAS_DISPATCH)
    if (simd::level() == simd::kAvx512) {
      put_lines(dst, src, n);
      return;
    }
#endif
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

// Whether the page holding p is resident (mincore), i.e. has been touched before. A fresh
// anonymous mapping (numpy's np.empty of a large array) is not until it is written. Unknown
// (mincore fails: not a mapping it reports on) counts as resident.
inline bool touched_before(const void* p) {
  static const std::uintptr_t page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(p) & ~(page - 1);
  unsigned char resident = 1;
  if (mincore(reinterpret_cast<void*>(at), 1, &resident) != 0) return true;
  return (resident & 1u) != 0;
}

// Whether a kernel writes the n numbers at out with streaming stores: n * 8 bytes of at
// least kStreamBytes, and memory written before (its middle page resident: one system call
// a batch). Into a fresh output, ordinary stores (the header says why).
inline bool stream_into(const double* out, std::size_t n) {
  return n * sizeof(double) >= kStreamBytes && touched_before(out + n / 2);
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

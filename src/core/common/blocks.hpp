// The block loop the row kernels share (kinematics/cucumber.cpp, dh.cpp, pinocchio/chain.cpp):
// rows taken Block at a time into a small buffer that stays in L1, each finished block put into
// the output (streamed when asked, common/stream.hpp); the frames of a block of rows,
// structure of arrays, with their 4 x 4 row-major form; and the finiteness proof of a block's
// input, which the kernels report as the first row holding a NaN or an infinity (so that the
// caller refuses the batch without a second pass over it).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "common/simd.hpp"
#include "common/stream.hpp"

// A lambda given to over_blocks is inlined into the kernel's SIMD clone (a lambda does
// not take its function's target attribute when it is compiled on its own).
#if defined(__GNUC__)
#define CUKEKIN_LAMBDA_INLINE __attribute__((always_inline))
#else
#define CUKEKIN_LAMBDA_INLINE
#endif

namespace cukekin {

// Whether the n numbers at x are all finite. x - x is +0 for a finite x and NaN for NaN
// and the infinities, so the or of its bits is zero exactly when every x is finite: an
// integer or-reduction, which vectorises (a bool's does not), over numbers the kernel has
// just read (in L1). Not folded away: the kernels are built without -ffinite-math-only.
CUKEKIN_INLINE bool all_finite(const double* x, std::size_t n) {
  std::uint64_t bits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = x[i] - x[i];
    std::uint64_t u;
    std::memcpy(&u, &d, sizeof u);
    bits |= u;
  }
  return bits == 0;
}

// The first of m rows (width numbers each, contiguous) holding a non-finite number, or m.
inline std::size_t first_nonfinite_row(const double* x, std::size_t m, std::size_t width) {
  for (std::size_t r = 0; r < m; ++r)
    if (!all_finite(x + r * width, width)) return r;
  return m;
}

// Asks the caches for the input rows two blocks past x (Block rows of `width` numbers, one
// prefetch a cache line), where at least three blocks are left. A block's work is long
// (a few thousand cycles) and reads its rows in one burst: the hardware prefetchers, which
// follow the demand loads, do not run far enough ahead, and a batch too big for the caches
// then waited on memory at the start of every block (the cucumber Jacobian into an
// L2-resident output, one thread: 11.6-12.3 ms a 1e6 rows without, 9.1-9.6 ms with;
// docs/performance.md). Prefetches change no number.
template <int Block>
CUKEKIN_INLINE void prefetch_ahead(const double* x, std::size_t width, std::size_t rows_left) {
  constexpr std::size_t kAhead = 2;  // blocks
  if (rows_left < (kAhead + 1) * Block) return;
  const char* p = reinterpret_cast<const char*>(x + kAhead * Block * width);
  const std::size_t bytes = Block * width * sizeof(double);
  for (std::size_t k = 0; k < bytes; k += 64) __builtin_prefetch(p + k, 0, 3);
}

// The lowest of the rows that threads report non-finite (`none` until one does): each
// piece of a split batch reports its own first, and the call returns the least.
class FirstRow {
 public:
  explicit FirstRow(std::size_t none) : row_(none) {}
  void report(std::size_t row) {
    std::size_t seen = row_.load(std::memory_order_relaxed);
    while (row < seen && !row_.compare_exchange_weak(seen, row, std::memory_order_relaxed)) {
    }
  }
  std::size_t get() const { return row_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::size_t> row_;
};

// body(lo, m) fills rows lo .. lo + m of the output, `width` numbers each, into `block`
// (Block * width numbers); then they are put into out.
template <int Block, class Body>
CUKEKIN_INLINE void over_blocks(std::size_t rows, std::size_t width, double* block, double* out,
                                bool stream, const Body& body) {
  for (std::size_t lo = 0; lo < rows; lo += Block) {
    const int m = static_cast<int>(rows - lo < Block ? rows - lo : Block);
    body(lo, m);
    put(out + width * lo, block, static_cast<std::size_t>(m) * width, stream);
  }
  stream_fence(stream);
}

// A block's frames: rotation entries r[3 i + j] (row i, column j) and origin p[i].
template <int Block>
struct BlockFrames {
  double r[9][Block];
  double p[3][Block];
};

// Rows of a block written from its columns: row r of `dst` (stride numbers apart) gets
// cols[k][r] at k, for k < width and r < m. Where the AVX-512 kernels run, full groups of
// 8 rows are transposed 8 columns at a time in registers (GCC's vector extension: three
// rounds of two-source shuffles, 24 a group) and stored as whole vectors, instead of one
// scalar store per number; elsewhere, and for the last rows, one number at a time. The
// numbers are moved, never computed: every path writes the same bits.
template <int Block>
CUKEKIN_INLINE void put_rows(const double* const* cols, int width, int m, double* dst,
                             std::size_t stride) {
  int r = 0;
#if defined(CUKEKIN_HAS_DISPATCH)
  if (simd::level() == simd::kAvx512 && width % 8 == 0) {
    typedef double V8 __attribute__((vector_size(64)));
    typedef long long M8 __attribute__((vector_size(64)));
    for (; r + 8 <= m; r += 8) {
      for (int k0 = 0; k0 < width; k0 += 8) {
        V8 a[8], b[8];
        for (int k = 0; k < 8; ++k) std::memcpy(&a[k], cols[k0 + k] + r, sizeof(V8));
        for (int k = 0; k < 8; k += 2) {  // pairs of rows: (a_k[i], a_k+1[i]) side by side
          b[k] = __builtin_shuffle(a[k], a[k + 1], M8{0, 8, 2, 10, 4, 12, 6, 14});
          b[k + 1] = __builtin_shuffle(a[k], a[k + 1], M8{1, 9, 3, 11, 5, 13, 7, 15});
        }
        for (int k = 0; k < 8; k += 4) {  // quads
          for (int j = 0; j < 2; ++j) {
            a[k + j] = __builtin_shuffle(b[k + j], b[k + j + 2], M8{0, 1, 8, 9, 4, 5, 12, 13});
            a[k + j + 2] = __builtin_shuffle(b[k + j], b[k + j + 2], M8{2, 3, 10, 11, 6, 7, 14, 15});
          }
        }
        for (int j = 0; j < 4; ++j) {  // halves: row j and row j + 4
          b[j] = __builtin_shuffle(a[j], a[j + 4], M8{0, 1, 2, 3, 8, 9, 10, 11});
          b[j + 4] = __builtin_shuffle(a[j], a[j + 4], M8{4, 5, 6, 7, 12, 13, 14, 15});
        }
        for (int j = 0; j < 8; ++j)  // b[j]: row r + j
          std::memcpy(dst + (r + j) * stride + k0, &b[j], sizeof(V8));
      }
    }
  }
#endif
  for (; r < m; ++r)
    for (int k = 0; k < width; ++k) dst[r * stride + k] = cols[k][r];
}

// Rows 0 .. m of f as 4 x 4 row-major transforms, 16 numbers per row into t.
template <int Block>
struct BlockConstants {
  alignas(64) double zeros[Block];
  alignas(64) double ones[Block];
};

template <int Block>
constexpr BlockConstants<Block> block_constants() {
  BlockConstants<Block> c{};
  for (int i = 0; i < Block; ++i) {
    c.zeros[i] = 0.0;
    c.ones[i] = 1.0;
  }
  return c;
}

template <int Block>
inline constexpr BlockConstants<Block> kBlockConstants = block_constants<Block>();

template <int Block>
CUKEKIN_INLINE void put_transforms(const BlockFrames<Block>& f, int m, double* t) {
  const double* zero = kBlockConstants<Block>.zeros;
  const double* const cols[16] = {f.r[0], f.r[1], f.r[2], f.p[0], f.r[3], f.r[4], f.r[5], f.p[1],
                                  f.r[6], f.r[7], f.r[8], f.p[2], zero, zero, zero,
                                  kBlockConstants<Block>.ones};
#if defined(CUKEKIN_HAS_DISPATCH)
  if (simd::level() == simd::kAvx512) {
    put_rows<Block>(cols, 16, m, t, 16);
    return;
  }
#endif
  (void)cols;
  for (int row = 0; row < m; ++row, t += 16) {  // the narrower paths: one number at a time
    for (int i = 0; i < 3; ++i) {
      t[4 * i] = f.r[3 * i][row];
      t[4 * i + 1] = f.r[3 * i + 1][row];
      t[4 * i + 2] = f.r[3 * i + 2][row];
      t[4 * i + 3] = f.p[i][row];
    }
    t[12] = 0.0;
    t[13] = 0.0;
    t[14] = 0.0;
    t[15] = 1.0;
  }
}

}  // namespace cukekin

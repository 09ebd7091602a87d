// The block loop the row kernels share (kinematics/cucumber.cpp, dh.cpp, pinocchio/chain.cpp):
// rows taken Block at a time into a small buffer that stays in L1, each finished block put into
// the output (streamed when asked, common/stream.hpp); and the frames of a block of rows,
// structure of arrays, with their 4 x 4 row-major form.
#pragma once

#include <cstddef>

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

// Rows 0 .. m of f as 4 x 4 row-major transforms, 16 numbers per row into t.
template <int Block>
CUKEKIN_INLINE void put_transforms(const BlockFrames<Block>& f, int m, double* t) {
  for (int row = 0; row < m; ++row, t += 16) {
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

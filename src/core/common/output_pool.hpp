// The large outputs of the batch kernels, mapped 2 MB aligned and recycled.
//
// A batch FK or Jacobian of 1e6 rows writes 128-192 MB. Into fresh memory each call pays
// the kernel's zeroing of every page on its first touch (one fault per 2 MB huge page) and
// the unmapping when the result is freed: on the 2-core VM that is the whole of the fill's
// floor (docs/performance.md). A production allocator keeps such memory mapped for the next
// request instead (jemalloc's dirty and muzzy pages, PyTorch's caching allocator); so does
// this pool. An output given back is kept, up to a few mappings and a byte cap, with
// madvise(MADV_FREE): the kernel may take its pages back under memory pressure (a later
// write then faults in a zero page, still correct); until then the next request of a fitting
// size writes into pages that are mapped already: no fault, no zeroing, and (being resident)
// streamed (common/stream.hpp).
//
// Plain code: no Python. The binding (bindings/kin.cpp) wraps a block in a numpy array whose
// owner gives it back when the last view of it dies.
#pragma once

#include <cstddef>

namespace cukekin {

// Every block is a whole number of these, and starts on one (the x86-64 huge page) [bytes].
constexpr std::size_t kOutputAlign = std::size_t{2} << 20;

// At most this many blocks are kept at once (a loop that alternates FK and Jacobian, or that
// holds its previous result while the next is made, needs two or three).
constexpr std::size_t kOutputPoolEntries = 8;

// The byte cap without CUKEKIN_OUTPUT_CACHE_MB: 1 GiB, and no more than an eighth of the
// machine's memory.
constexpr std::size_t kOutputPoolDefaultBytes = std::size_t{1} << 30;

// One mapping: its start and its length [bytes], both multiples of kOutputAlign.
struct OutputBlock {
  void* data = nullptr;
  std::size_t bytes = 0;
};

// The pool's byte cap, read at each call: CUKEKIN_OUTPUT_CACHE_MB when it is a non-negative
// decimal integer (megabytes, 0: keep nothing; ASCII blanks around it ignored), else the
// default above.
std::size_t output_pool_cap();

// A block of at least `bytes` (rounded up to kOutputAlign: `want`): a kept one whose length
// lies in [want, 2 want] (the shortest such, the last given back among equals), else a fresh
// mapping, made huge-page eligible (MADV_HUGEPAGE). Kept blocks over a cap lowered since
// they were given back are unmapped first (the cap 0 hands out none). Where a fresh mapping
// fails, every kept block is unmapped and it is tried once more (the kept ones may be what
// took the address space or the commit charge). An empty block when the system has no
// memory for it even so. Thread-safe.
OutputBlock take_output(std::size_t bytes);

// Gives back a block from take_output: kept (MADV_FREE) when the cap allows, the oldest kept
// ones unmapped to make room; else unmapped. Thread-safe.
void give_back_output(OutputBlock block) noexcept;

// What the pool holds now.
struct OutputPoolState {
  std::size_t entries = 0;
  std::size_t bytes = 0;
  std::size_t cap = 0;
};
OutputPoolState output_pool_state();

}  // namespace cukekin

// Runtime SIMD dispatch for the kinematics kernels.
//
// A function marked CUKEKIN_CLONES is compiled for the baseline (x86-64) and for
// AVX2 and AVX-512F, and glibc picks the best one at load time (an ifunc): the
// wheel stays portable, no -march=native. Elsewhere it is compiled once.
// All clones compute the same IEEE operations in the same order (the module is
// built with -ffp-contract=off), so their results are identical bit for bit.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define CUKEKIN_CLONES __attribute__((target_clones("default", "avx2", "avx512f")))
#else
#define CUKEKIN_CLONES
#endif

#if defined(__GNUC__)
#define CUKEKIN_INLINE inline __attribute__((always_inline))
#else
#define CUKEKIN_INLINE inline
#endif

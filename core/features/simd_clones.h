// FACET_SIMD_CLONES: a pixel loop's function is built twice, for AVX2 and for
// plain x86-64, and the dynamic loader picks the one the CPU runs (GCC /
// Clang target_clones, an ifunc). The loops are written to vectorise, so the
// AVX2 build does the same work in half as many vector instructions; FMA is
// not enabled, so both builds do the same float operations and give the same
// results. It goes on the definition only (GCC emits the clones with it),
// which Clang wants ahead of any call in the same file. Elsewhere (not
// x86-64, other compilers) it is empty.
#pragma once

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define FACET_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define FACET_SIMD_CLONES
#endif

// Where a pixel's samples lie. One sample: the pixel's centre. N samples: Kensler's correlated
// multi-jittered pattern (A. Kensler, "Correlated Multi-Jittered Sampling", Pixar Technical Memo
// 13-01, 2013): stratified in m x n cells (m·n = N) and in each of x and y alone, shuffled per
// pixel from (pixel, seed), so the same seed always gives the same pattern.
#pragma once
#include "types.h"

namespace lumen {
inline constexpr int kSubpixelBits = 8;               // 1/256 pixel, as GPUs
inline constexpr int kSubpixelScale = 1 << kSubpixelBits;

// Offset of sample s of `spp` inside pixel (px, py), in subpixel units, each in [0, 256).
ivec2 sample_offset(int px, int py, int s, int spp, uint64_t seed);
// sample_offset() of every sample of pixels (x0, y) .. (x0 + count - 1, y), into
// out[j·spp + s]: the pixels' hashes once, and for powers of two one SIMD loop.
void sample_offsets_row(int x0, int y, int count, int spp, uint64_t seed, ivec2* out);

// Point s of an n-point correlated multi-jittered pattern in [0, 1)², shuffled by `pattern`.
vec2 stratified_sample(int s, int n, uint32_t pattern);
// The fewest points, n or more, whose m x k cells are no more than twice as long as they are
// wide (k ≤ 2m): a prime n has 1 x n cells, stratified in x and y alone, not in the plane, and
// errs at an edge as a square of about half as many points does (17 as 9,
// tests/cpp/test_sample_pattern.cpp; on a soft shadow, 17 points 1.7 times 16's).
// 1, 2, 4, 6, 8, 9, 12, 15, 16, 18, 20, 24, 25, …
int well_stratified_count(int n);
// A well-mixed 32-bit hash of a pixel, a sample index and the seed, to select patterns.
uint32_t pattern_hash(int px, int py, int s, uint64_t seed);
}  // namespace lumen

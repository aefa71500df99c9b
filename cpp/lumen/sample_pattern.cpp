#include "sample_pattern.h"

#include <algorithm>
#include <cmath>

namespace lumen {

// Kensler's hash-based permutation of [0, l) selected by p (his Listing 3).
static unsigned permute(unsigned i, unsigned l, unsigned p) {
  unsigned w = l - 1;
  w |= w >> 1; w |= w >> 2; w |= w >> 4; w |= w >> 8; w |= w >> 16;
  do {
    i ^= p; i *= 0xe170893du; i ^= p >> 16; i ^= (i & w) >> 4; i ^= p >> 8; i *= 0x0929eb3fu;
    i ^= p >> 23; i ^= (i & w) >> 1; i *= 1u | p >> 27; i *= 0x6935fa69u; i ^= (i & w) >> 11;
    i *= 0x74dcb303u; i ^= (i & w) >> 2; i *= 0x9e501cc3u; i ^= (i & w) >> 2; i *= 0xc860a3dfu;
    i &= w; i ^= i >> 5;
  } while (i >= l);
  return (i + p) % l;
}

// permute() when l is a power of two, w = l - 1: its loop runs once (every i & w, and i ^ i >> 5
// after it, is below l) and (i + p) % l is (i + p) & w. Without the loop, a SIMD loop can take it.
static inline unsigned permute_pow2(unsigned i, unsigned w, unsigned p) {
  i ^= p; i *= 0xe170893du; i ^= p >> 16; i ^= (i & w) >> 4; i ^= p >> 8; i *= 0x0929eb3fu;
  i ^= p >> 23; i ^= (i & w) >> 1; i *= 1u | p >> 27; i *= 0x6935fa69u; i ^= (i & w) >> 11;
  i *= 0x74dcb303u; i ^= (i & w) >> 2; i *= 0x9e501cc3u; i ^= (i & w) >> 2; i *= 0xc860a3dfu;
  i &= w; i ^= i >> 5;
  return (i + p) & w;
}

// Kensler's hash to [0, 1) (his Listing 2).
static float hash_to_unit(unsigned i, unsigned p) {
  i ^= p; i ^= i >> 17; i ^= i >> 10; i *= 0xb36534e5u; i ^= i >> 12; i ^= i >> 21;
  i *= 0x93fc4795u; i ^= 0xdf6e307fu; i ^= i >> 17; i *= 1u | p >> 18;
  return float(i) * (1.0f / 4294967808.0f);
}

static unsigned pixel_hash(int px, int py, uint64_t seed) {
  uint64_t h = (uint64_t(uint32_t(px)) << 32 | uint32_t(py)) ^ (seed * 0x9e3779b97f4a7c15ull);
  h ^= h >> 33; h *= 0xff51afd7ed558ccdull; h ^= h >> 33; h *= 0xc4ceb9fe1a85ec53ull; h ^= h >> 33;
  return unsigned(h);
}

// m x k cells with m·k = n, as square as the divisors of n allow.
static int cell_columns(int n) {
  int m = int(std::sqrt(double(n)));
  while (n % m != 0) --m;
  return m;
}

int well_stratified_count(int n) {
  for (int c = std::max(n, 1);; ++c)
    if (c / cell_columns(c) <= 2 * cell_columns(c)) return c;
}

// Point s of the pattern p of n = m·k points.
static vec2 stratified_point(int s, int m, int k, uint32_t p) {
  int sx = int(permute(unsigned(s % m), unsigned(m), p * 0xa511e9b3u));
  int sy = int(permute(unsigned(s / m), unsigned(k), p * 0x63d83595u));
  float jx = hash_to_unit(unsigned(s), p * 0xa399d265u);
  float jy = hash_to_unit(unsigned(s), p * 0x711ad6a5u);
  return vec2((float(s % m) + (float(sy) + jx) / float(k)) / float(m),
              (float(s / m) + (float(sx) + jy) / float(m)) / float(k));
}

vec2 stratified_sample(int s, int n, uint32_t p) {
  if (n <= 1) return vec2(hash_to_unit(0u, p * 0xa399d265u), hash_to_unit(0u, p * 0x711ad6a5u));
  const int m = cell_columns(n);
  return stratified_point(s, m, n / m, p);
}

uint32_t pattern_hash(int px, int py, int s, uint64_t seed) {
  return pixel_hash(px, py, seed ^ (uint64_t(uint32_t(s)) * 0xd1b54a32d192ed03ull));
}

static int to_fixed(float x) { return std::min(kSubpixelScale - 1, int(x * kSubpixelScale)); }

ivec2 sample_offset(int px, int py, int s, int spp, uint64_t seed) {
  if (spp <= 1) return ivec2(kSubpixelScale / 2);
  vec2 u = stratified_sample(s, spp, pixel_hash(px, py, seed));
  return ivec2(to_fixed(u.x), to_fixed(u.y));
}

void sample_offsets_row(int x0, int y, int count, int spp, uint64_t seed, ivec2* out) {
  if (spp <= 1) {
    for (int j = 0; j < count; ++j) out[j] = ivec2(kSubpixelScale / 2);
    return;
  }
  const int m = cell_columns(spp), k = spp / m;
  constexpr int kMaxSamples = 1024, kMaxCells = kMaxSamples;  // (render.spp's limit; more, point by point)
  if (spp > kMaxSamples) {
    for (int j = 0; j < count; ++j)
      for (int s = 0; s < spp; ++s) out[size_t(j) * size_t(spp) + size_t(s)] = sample_offset(x0 + j, y, s, spp, seed);
    return;
  }
  if ((m & (m - 1)) != 0 || (k & (k - 1)) != 0) {
    // Cells of other counts: stratified_point(), with each pixel's two shuffles of its columns
    // and rows drawn once (m + k calls of permute(), whose loop walks cycles, not 2·spp: at 25
    // samples the rasterisation took twice as long per sample as at 16).
    int32_t column[kMaxCells], row[kMaxCells], column_of[kMaxSamples], row_of[kMaxSamples];
    for (int s = 0; s < spp; ++s) column_of[s] = s % m, row_of[s] = s / m;
    const float fm = float(m), fk = float(k);
    for (int j = 0; j < count; ++j) {
      const uint32_t p = pixel_hash(x0 + j, y, seed);
      for (int i = 0; i < m; ++i) column[i] = int32_t(permute(unsigned(i), unsigned(m), p * 0xa511e9b3u));
      for (int i = 0; i < k; ++i) row[i] = int32_t(permute(unsigned(i), unsigned(k), p * 0x63d83595u));
      int32_t* o = &out[size_t(j) * size_t(spp)].x;
#pragma GCC ivdep
      for (int s = 0; s < spp; ++s) {
        const int c = column_of[s], r = row_of[s];
        const float jx = hash_to_unit(unsigned(s), p * 0xa399d265u);
        const float jy = hash_to_unit(unsigned(s), p * 0x711ad6a5u);
        const float ux = (float(c) + (float(row[r]) + jx) / fk) / fm;
        const float uy = (float(r) + (float(column[c]) + jy) / fm) / fk;
        o[2 * s] = to_fixed(ux), o[2 * s + 1] = to_fixed(uy);
      }
    }
    return;
  }
  // Powers of two: stratified_point() with permute_pow2(), as one loop over the row's samples.
  int bits = 0;
  while ((1 << bits) < spp) ++bits;
  const unsigned wm = unsigned(m - 1), wk = unsigned(k - 1);
  int mbits = 0;
  while ((1 << mbits) < m) ++mbits;
  const float fm = float(m), fk = float(k);
  constexpr int kChunk = 64;  // pixels whose hashes are taken at once
  uint32_t hash[kChunk];
  for (int j0 = 0; j0 < count; j0 += kChunk) {
    const int n = std::min(kChunk, count - j0);
    for (int j = 0; j < n; ++j) hash[j] = pixel_hash(x0 + j0 + j, y, seed);
    int32_t* o = &out[size_t(j0) * size_t(spp)].x;
#pragma GCC ivdep
    for (int i = 0; i < n * spp; ++i) {
      const uint32_t p = hash[i >> bits];
      const unsigned s = unsigned(i) & unsigned(spp - 1);
      const int sx = int(permute_pow2(s & wm, wm, p * 0xa511e9b3u));
      const int sy = int(permute_pow2(s >> mbits, wk, p * 0x63d83595u));
      const float jx = hash_to_unit(s, p * 0xa399d265u);
      const float jy = hash_to_unit(s, p * 0x711ad6a5u);
      const float ux = (float(s & wm) + (float(sy) + jx) / fk) / fm;
      const float uy = (float(s >> mbits) + (float(sx) + jy) / fm) / fk;
      o[2 * i] = to_fixed(ux), o[2 * i + 1] = to_fixed(uy);
    }
  }
}

}  // namespace lumen

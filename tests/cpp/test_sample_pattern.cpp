// Sample positions inside a pixel (sample_pattern.h): the centre for one sample; Kensler's
// correlated multi-jittered pattern otherwise, stratified in x alone, in y alone, and in m x n
// cells, reproducible from the seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <vector>

#include "lumen/sample_pattern.h"

using namespace lumen;

namespace {

std::vector<ivec2> pattern(int px, int py, int spp, uint64_t seed) {
  std::vector<ivec2> out;
  for (int s = 0; s < spp; ++s) out.push_back(sample_offset(px, py, s, spp, seed));
  return out;
}

// Can the 1-D sample coordinates (fixed point, in [0, 256)) be matched one to one with the spp
// strata [k·256/spp, (k+1)·256/spp)? Offset o stands for the interval [o, o+1) of continuous
// positions, truncated to the grid; it is compatible with stratum k when the two intervals meet.
// For 1-D intervals sorted by position the matching exists iff the k-th smallest is compatible
// with stratum k. When 256 is a multiple of spp this is the exact test floor(o·spp/256) = k.
bool stratified_1d(std::vector<int> v, int spp) {
  std::sort(v.begin(), v.end());
  for (int k = 0; k < spp; ++k) {
    // [v, v+1) meets [256k/spp, 256(k+1)/spp)  ⇔  v·spp < 256(k+1)  and  (v+1)·spp > 256k.
    if (!(int64_t(v[k]) * spp < int64_t(kSubpixelScale) * (k + 1))) return false;
    if (!((int64_t(v[k]) + 1) * spp > int64_t(kSubpixelScale) * k)) return false;
  }
  return true;
}

// Offset o (the continuous interval [o, o+1) in 1/256 units) can lie in stratum k of `count`.
bool meets(int o, int k, int count) {
  return int64_t(o) * count < int64_t(kSubpixelScale) * (k + 1) &&
         (int64_t(o) + 1) * count > int64_t(kSubpixelScale) * k;
}

// Is there a one-to-one assignment of the samples to the m x n cells, each sample to a cell
// its (truncated) position is compatible with? Kuhn's augmenting paths.
bool one_per_cell(const std::vector<ivec2>& pat, int m, int n) {
  const int cells = m * n;
  std::vector<int> owner(cells, -1);
  std::function<bool(int, std::vector<char>&)> place = [&](int s, std::vector<char>& seen) {
    for (int c = 0; c < cells; ++c) {
      if (seen[c] || !meets(pat[s].x, c % m, m) || !meets(pat[s].y, c / m, n)) continue;
      seen[c] = 1;
      if (owner[c] < 0 || place(owner[c], seen)) {
        owner[c] = s;
        return true;
      }
    }
    return false;
  };
  for (int s = 0; s < int(pat.size()); ++s) {
    std::vector<char> seen(cells, 0);
    if (!place(s, seen)) return false;
  }
  return true;
}

int cells_m(int spp) {
  int m = 1;
  while ((m + 1) * (m + 1) <= spp) ++m;
  while (spp % m != 0) --m;
  return m;
}

}  // namespace

TEST(SamplePattern, OneSampleIsThePixelCentre) {
  for (int y = -3; y < 40; y += 7)
    for (int x = -2; x < 50; x += 5)
      for (uint64_t seed : {0ull, 1ull, 12345ull})
        EXPECT_EQ(sample_offset(x, y, 0, 1, seed), ivec2(128, 128));
}

TEST(SamplePattern, OffsetsInsideThePixel) {
  for (int spp : {2, 3, 4, 5, 7, 9, 16, 64, 100, 256, 1024})
    for (int p = 0; p < 50; ++p)
      for (const ivec2& o : pattern(p * 7 - 13, p * 3 + 1, spp, uint64_t(p)))
        for (int k = 0; k < 2; ++k) {
          ASSERT_GE(o[k], 0) << spp;
          ASSERT_LT(o[k], kSubpixelScale) << spp;
        }
}

// N-rooks in each dimension: every column stratum and every row stratum holds one sample.
TEST(SamplePattern, StratifiedInEachDimension) {
  for (int spp : {2, 4, 7, 9, 16, 64}) {
    SCOPED_TRACE(testing::Message() << "spp " << spp);
    int failures = 0;
    for (int py = 0; py < 24; ++py)
      for (int px = 0; px < 24; ++px) {
        std::vector<ivec2> pat = pattern(px, py, spp, uint64_t(px * 31 + py));
        std::vector<int> xs, ys;
        for (const ivec2& o : pat) {
          xs.push_back(o.x);
          ys.push_back(o.y);
        }
        if (!stratified_1d(xs, spp) || !stratified_1d(ys, spp)) {
          if (++failures <= 3) ADD_FAILURE() << "pixel " << px << "," << py << " not stratified";
        }
        if (kSubpixelScale % spp == 0) {
          // Exactly one sample per stratum.
          std::set<int> sx, sy;
          for (const ivec2& o : pat) {
            sx.insert(o.x * spp / kSubpixelScale);
            sy.insert(o.y * spp / kSubpixelScale);
          }
          EXPECT_EQ(int(sx.size()), spp) << "pixel " << px << "," << py;
          EXPECT_EQ(int(sy.size()), spp) << "pixel " << px << "," << py;
        }
      }
    EXPECT_EQ(failures, 0);
  }
}

// Stratified in 2-D too: m x n cells (m·n = spp, as square as the divisors allow), one sample each.
TEST(SamplePattern, StratifiedInCells) {
  for (int spp : {4, 9, 16, 64, 6, 12}) {
    const int m = cells_m(spp), n = spp / m;  // 2x2, 3x3, 4x4, 8x8, 2x3, 3x4
    for (int p = 0; p < 100; ++p) {
      const std::vector<ivec2> pat = pattern(p % 10, p / 10, spp, 99);
      EXPECT_TRUE(one_per_cell(pat, m, n)) << "spp " << spp << " pixel " << p;
      if (kSubpixelScale % m == 0 && kSubpixelScale % n == 0) {  // exact on the grid
        std::set<std::pair<int, int>> cells;
        for (const ivec2& o : pat) cells.insert({o.x * m / kSubpixelScale, o.y * n / kSubpixelScale});
        EXPECT_EQ(int(cells.size()), spp) << "spp " << spp << " pixel " << p;
      }
    }
  }
}

TEST(SamplePattern, SameSeedSamePattern) {
  for (int spp : {2, 7, 16, 64})
    for (int p = 0; p < 20; ++p)
      EXPECT_EQ(pattern(p, 2 * p, spp, 77), pattern(p, 2 * p, spp, 77));
}

TEST(SamplePattern, DifferentSeedDifferentPattern) {
  for (int spp : {2, 4, 7, 9, 16, 64}) {
    int same = 0;
    for (int p = 0; p < 64; ++p)
      if (pattern(p % 8, p / 8, spp, 1) == pattern(p % 8, p / 8, spp, 2)) ++same;
    // With 2 samples two patterns can agree by chance; with more, essentially never.
    EXPECT_LE(same, spp == 2 ? 16 : 1) << "spp " << spp;
  }
}

// Neighbouring pixels get different patterns (the shuffle depends on the pixel).
TEST(SamplePattern, PixelsDecorrelated) {
  for (int spp : {4, 16}) {
    std::set<std::vector<int>> distinct;
    for (int p = 0; p < 64; ++p) {
      std::vector<int> flat;
      for (const ivec2& o : pattern(p % 8, p / 8, spp, 3)) {
        flat.push_back(o.x);
        flat.push_back(o.y);
      }
      distinct.insert(flat);
    }
    EXPECT_GE(distinct.size(), 60u) << "spp " << spp;
  }
}

// The samples of a pixel are spread over it: their mean is near the centre.
TEST(SamplePattern, MeanNearTheCentre) {
  for (int spp : {16, 64}) {
    for (int p = 0; p < 20; ++p) {
      dvec3 sum(0.0);
      for (const ivec2& o : pattern(p, 0, spp, 5)) sum += dvec3(o.x, o.y, 0);
      EXPECT_NEAR(sum.x / spp, 127.5, 256.0 / spp + 1) << spp;
      EXPECT_NEAR(sum.y / spp, 127.5, 256.0 / spp + 1) << spp;
    }
  }
}

// A row's offsets at once are each sample's own, for every count from 1 to 64 (powers of two
// take their own SIMD loop), rows longer than the loop's chunk of pixels included.
TEST(SamplePattern, AllOffsetsOfARowAtOnce) {
  for (int spp = 1; spp <= 64; ++spp)
    for (int x0 : {0, 5, 1000})
      for (uint64_t seed : {0ull, 3ull, 1ull << 40}) {
        const int count = 70;
        std::vector<ivec2> row(static_cast<size_t>(count * spp));
        sample_offsets_row(x0, 7, count, spp, seed, row.data());
        for (int j = 0; j < count; ++j)
          for (int s = 0; s < spp; ++s)
            ASSERT_EQ(row[size_t(j * spp + s)], sample_offset(x0 + j, 7, s, spp, seed))
                << "spp " << spp << ", pixel " << x0 + j << ", sample " << s << ", seed " << seed;
      }
}

// The RMS error of n points' estimate of the area under a slanted edge (a soft shadow's or a
// silhouette's), over 4000 patterns.
static double edge_coverage_rms(int n) {
  const auto below = [](vec2 u) { return u.y < 0.21f + 0.57f * u.x; };  // area 0.21 + 0.285
  double sum = 0.0;
  for (uint32_t p = 0; p < 4000; ++p) {
    int inside = 0;
    for (int s = 0; s < n; ++s) inside += below(stratified_sample(s, n, pattern_hash(int(p), 3, 0, 11)));
    const double e = double(inside) / n - 0.495;
    sum += e * e;
  }
  return std::sqrt(sum / 4000.0);
}

// A prime count's cells are 1 x n: stratified in x and y alone, not in the plane, it errs at an
// edge as a square of half as many points does (17 as 9, 11 more than 9); the error budget's
// counts are the well-stratified ones, cells at most twice as long as wide.
TEST(SamplePattern, APrimeCountErrsAtAnEdgeMoreThanAWellStratifiedOne) {
  const double e9 = edge_coverage_rms(9), e11 = edge_coverage_rms(11), e16 = edge_coverage_rms(16),
               e17 = edge_coverage_rms(17), e18 = edge_coverage_rms(18);  // 0.066 0.084 0.050 0.065 0.041
  EXPECT_GT(e17, 0.95 * e9);
  EXPECT_GT(e11, 1.15 * e9);
  EXPECT_GT(e17, 1.2 * e16);
  EXPECT_GT(e17, 1.4 * e18);
  const std::vector<int> first = {1, 2, 4, 4, 6, 6, 8, 8, 9, 12, 12, 12, 15, 15, 15, 16, 18, 18, 20, 20};
  for (int n = 1; n <= 20; ++n) EXPECT_EQ(well_stratified_count(n), first[size_t(n - 1)]) << n;
  for (int n = 1; n <= 1024; ++n) {
    const int c = well_stratified_count(n);
    int m = int(std::sqrt(double(c)));
    while (c % m != 0) --m;
    EXPECT_GE(c, n);
    EXPECT_LE(c / m, 2 * m) << n;
    EXPECT_LE(c, n + n / 4 + 2) << n;  // (never far above)
  }
  EXPECT_EQ(well_stratified_count(256), 256);
  EXPECT_EQ(well_stratified_count(1024), 1024);
}

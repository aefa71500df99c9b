#include "lumen/pixel_buffer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace lumen;

#if defined(__SSE__)
constexpr bool STREAMS = true;  // (non-temporal stores on x86)
#else
constexpr bool STREAMS = false;
#endif

TEST(PixelBuffer, StartsOnACacheLine) {
  for (size_t n : {size_t(3), size_t(1000), size_t(1024 * 1024 * 3)}) {
    PixelBuffer a(n), b(n + 1);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(a.data()) % kPixelAlignment, 0u);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(b.data()) % kPixelAlignment, 0u);
  }
}

TEST(PixelBuffer, RowsStreamWhereTheyAreWholeCacheLines) {
  PixelBuffer image(size_t(1024) * 8 * 3);
  const float* p = image.data();
  EXPECT_EQ(streams_rows(p, 1024, 0, 32), STREAMS);  // 32 px: 384 bytes, 6 lines
  EXPECT_EQ(streams_rows(p, 1024, 992, 1024), STREAMS);
  EXPECT_EQ(streams_rows(p, 1024, 16, 32), STREAMS);      // 16 px: 192 bytes, 3 lines
  EXPECT_FALSE(streams_rows(p, 1024, 8, 32));             // starts within a line
  EXPECT_FALSE(streams_rows(p, 1024, 0, 24));             // ends within one
  EXPECT_FALSE(streams_rows(p, 1000, 0, 32));             // the rows below start within one
  EXPECT_FALSE(streams_rows(p + 4, 1024, 0, 32));         // the image does
}

// Streamed or not, a row is written the same: each float saturated at the largest, NaN kept.
TEST(PixelBuffer, AStreamedRowIsWrittenAsACopiedOne) {
  constexpr float kMax = std::numeric_limits<float>::max(), kInf = std::numeric_limits<float>::infinity();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const size_t n = 96;  // (a 32-pixel tile's row)
  std::vector<float> from(n);
  for (int trial = 0; trial < 50; ++trial) {
    for (size_t k = 0; k < n; ++k) from[k] = u(rng) * std::pow(10.0f, 40.0f * std::fabs(u(rng)));  // (to inf)
    const float specials[] = {kMax, -kMax, kInf, -kInf, std::nanf(""), 0.0f, -0.0f,
                              std::numeric_limits<float>::denorm_min()};
    for (size_t s = 0; s < std::size(specials); ++s) from[(trial + 7 * s) % n] = specials[s];
    PixelBuffer streamed(n), copied(n);
    ASSERT_EQ(streams_rows(streamed.data(), 32, 0, 32), STREAMS);
    write_row(from.data(), streamed.data(), n, streams_rows(streamed.data(), 32, 0, 32));
    end_streamed_rows();
    write_row(from.data(), copied.data(), n, false);
    for (size_t k = 0; k < n; ++k) {
      const float expected = std::isnan(from[k]) ? from[k] : std::min(from[k], kMax);
      if (std::isnan(expected)) {
        EXPECT_TRUE(std::isnan(streamed[k]) && std::isnan(copied[k])) << k;
        continue;
      }
      EXPECT_EQ(std::memcmp(&streamed[k], &expected, 4), 0) << k << ": " << from[k] << " -> " << streamed[k];
      EXPECT_EQ(std::memcmp(&copied[k], &expected, 4), 0) << k << ": " << from[k] << " -> " << copied[k];
    }
  }
}

// A freed frame's block is handed to the next frame of its size, and only to it: a frame of
// another size frees what was kept. (The count is process-wide; the test starts it from empty.)
TEST(PixelBuffer, AFreedFrameIsKeptForTheNextOfItsSize) {
  const size_t frame = size_t(1024) * 1024 * 3, other = size_t(512) * 512 * 3;
  { PixelBuffer drain(other + 1); }
  { PixelBuffer drain(other); }  // (frees the block of other + 1; keeps this one)
  { PixelBuffer drain(frame); }  // (frees the other; keeps this one)
  const float* first = nullptr;
  {
    PixelBuffer a(frame);
    first = a.data();
    a[frame - 1] = 1.0f;
  }
  EXPECT_EQ(kept_pixel_bytes(), frame * sizeof(float));
  {
    PixelBuffer b(frame);  // the block a freed
    EXPECT_EQ(b.data(), first);
    EXPECT_EQ(kept_pixel_bytes(), 0u);
    PixelBuffer c(frame), d(frame), e(frame);  // four alive, then freed: one kept
    EXPECT_EQ(reinterpret_cast<uintptr_t>(e.data()) % kPixelAlignment, 0u);
  }
  EXPECT_EQ(kept_pixel_bytes(), frame * sizeof(float));
  {
    PixelBuffer small(other);  // another size: the kept frames are freed
    EXPECT_EQ(kept_pixel_bytes(), 0u);
    PixelBuffer tiny(1000);  // below kRecycledPixelBytes: never kept
  }
  EXPECT_EQ(kept_pixel_bytes(), other * sizeof(float));
}

// Groups of samples in the machine's SIMD registers (std::experimental::simd, the Parallelism
// TS v2 in libstdc++): 16 floats with AVX-512, 8 with AVX2. Each operation rounds lane by lane
// as the scalar one does (IEEE square root and division included), so a loop written on these
// types gives the bits of the same loop on floats.
#pragma once
#include <cstddef>
#include <cstdint>

// (GCC 12's AVX-512 intrinsics warn of the undefined value they start from: its bug 105593)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <experimental/simd>
#pragma GCC diagnostic pop

namespace lumen::simd {

namespace stdx = std::experimental;
using floats = stdx::native_simd<float>;
using doubles = stdx::rebind_simd_t<double, floats>;
using int32s = stdx::rebind_simd_t<int32_t, floats>;
using uint32s = stdx::rebind_simd_t<uint32_t, floats>;
using mask = floats::mask_type;
inline constexpr size_t kWidth = floats::size();
// The most lanes any build uses: arrays padded to it hold whole groups.
inline constexpr size_t kMaxWidth = 16;
static_assert(kMaxWidth % kWidth == 0, "groups fit a padding of kMaxWidth");

[[gnu::always_inline]] inline floats load(const float* p) { return floats(p, stdx::element_aligned); }
[[gnu::always_inline]] inline void store(const floats& v, float* p) { v.copy_to(p, stdx::element_aligned); }
template <class V, class T>
[[gnu::always_inline]] inline void store_as(const V& v, T* p) { v.copy_to(p, stdx::element_aligned); }
// c ? a : b, lane by lane.
[[gnu::always_inline]] inline floats select(const mask& c, const floats& a, const floats& b) {
  floats r = b;
  stdx::where(c, r) = a;
  return r;
}
// The lanes below `lanes` (a group's valid ones at the end of an array).
[[gnu::always_inline]] inline mask first_lanes(size_t lanes) {
  const floats index([](auto j) { return float(size_t(j)); });
  return index < float(lanes);
}

}  // namespace lumen::simd

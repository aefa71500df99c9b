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

// The group kernels' functions are inlined wherever the compiler optimises (their values stay
// in registers); an unoptimised build (the sanitizers') keeps them calls, which compile in a
// fraction of the time.
// LUMEN_KERNEL_LAMBDA: the same for a lambda, after its parameters.
#if defined(__OPTIMIZE__)
#define LUMEN_KERNEL [[gnu::always_inline]] inline
#define LUMEN_KERNEL_LAMBDA __attribute__((always_inline))
#else
#define LUMEN_KERNEL inline
#define LUMEN_KERNEL_LAMBDA
#endif

namespace lumen::simd {

namespace stdx = std::experimental;
// A group of W floats (floats_of<4>: an SSE register's, on any machine of the last 20 years).
template <size_t W>
using floats_of = stdx::simd<float, stdx::simd_abi::deduce_t<float, W>>;
using floats = stdx::native_simd<float>;
template <class F>
using doubles_for = stdx::rebind_simd_t<double, F>;  // as many doubles as F has floats
template <class F>
using int32s_for = stdx::rebind_simd_t<int32_t, F>;
template <class F>
using uint32s_for = stdx::rebind_simd_t<uint32_t, F>;
using doubles = doubles_for<floats>;
using int32s = int32s_for<floats>;
using uint32s = uint32s_for<floats>;
using mask = floats::mask_type;
inline constexpr size_t kWidth = floats::size();
// The most lanes any build uses: arrays padded to it hold whole groups.
inline constexpr size_t kMaxWidth = 16;
static_assert(kMaxWidth % kWidth == 0, "groups fit a padding of kMaxWidth");

template <class F = floats>
LUMEN_KERNEL F load(const float* p) { return F(p, stdx::element_aligned); }
template <class V, class T>
LUMEN_KERNEL void store(const V& v, T* p) { v.copy_to(p, stdx::element_aligned); }
template <class T>
struct same_as {  // (a parameter of this type is not deduced: a float converts to a group)
  using type = T;
};
// c ? a : b, lane by lane.
template <class T, class Abi, class F = stdx::simd<T, Abi>>
LUMEN_KERNEL F select(const stdx::simd_mask<T, Abi>& c, const typename same_as<F>::type& a,
                      const typename same_as<F>::type& b) {
  F r = b;
  stdx::where(c, r) = a;
  return r;
}
// The lanes below `lanes` (a group's valid ones at the end of an array).
template <class F = floats>
LUMEN_KERNEL typename F::mask_type first_lanes(size_t lanes) {
  const F index([](auto j) { return float(size_t(j)); });
  return index < float(lanes);
}

}  // namespace lumen::simd

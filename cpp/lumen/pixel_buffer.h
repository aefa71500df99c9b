// An image's floats, which the renderer allocates without filling them first and keeps for the
// next frame once freed, and the rows it writes into them.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <new>
#include <utility>
#include <vector>
#if defined(__SSE__)
#include <immintrin.h>
#endif

namespace lumen {

// An allocator whose vectors leave new elements uninitialised (resize(n) does not fill them):
// the renderer writes every pixel, and a 1024² frame's 12 MB took 2 ms to fill with zeros first.
// Its memory starts on a cache line (kPixelAlignment), as do a frame's tile rows at 1 spp: they
// are written whole, past the caches (shading.cpp's resolve).
inline constexpr size_t kPixelAlignment = 64;

// Frame-sized blocks (kRecycledPixelBytes and up) come from allocate_pixels(): it hands back the
// block of the same size that free_pixels() kept last (one: a frame's), so that a caller who
// keeps the last image while the next one renders (`img = render(scene)` in a loop) does not pay
// for fresh memory on every frame. malloc returns such a block to the system when it is freed,
// and the next frame's 12 MB at 1024² then faults in page by page: 8.3 against 5.9 ms per frame
// on the bench's 11k-triangle scene. A request of another size first frees the kept block (no
// frame of that size could use it).
inline constexpr size_t kRecycledPixelBytes = size_t(1) << 20;
void* allocate_pixels(size_t bytes);
void free_pixels(void* block, size_t bytes);
size_t kept_pixel_bytes();  // the bytes free_pixels() holds for the next frame
template <class T>
struct UninitialisedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  UninitialisedAllocator() = default;
  template <class U>
  UninitialisedAllocator(const UninitialisedAllocator<U>&) {}
  T* allocate(size_t n) {
    if (n > std::numeric_limits<size_t>::max() / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(allocate_pixels(n * sizeof(T)));
  }
  void deallocate(T* p, size_t n) { free_pixels(p, n * sizeof(T)); }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    if constexpr (sizeof...(Args) == 0) ::new (static_cast<void*>(p)) U;
    else ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
using PixelBuffer = std::vector<float, UninitialisedAllocator<float>>;

// Whether the pixels [x0, x1) of every row of an RGB image `image_width` wide are whole cache
// lines of it: then a row written whole can bypass the caches, not read first.
inline bool streams_rows(const float* image, int image_width, int x0, int x1) {
#if defined(__SSE__)
  const auto lines = [](size_t pixels) { return pixels * 3 * sizeof(float) % kPixelAlignment == 0; };
  return reinterpret_cast<uintptr_t>(image) % kPixelAlignment == 0 && lines(size_t(image_width)) &&
         lines(size_t(x0)) && lines(size_t(x1 - x0));
#else
  (void)image, (void)image_width, (void)x0, (void)x1;
  return false;
#endif
}

// n floats of a row into the image, saturated at the largest float (a NaN stays one); `streamed`
// (where streams_rows()) in non-temporal stores, which end_streamed_rows() completes.
inline void write_row(const float* from, float* to, size_t n, bool streamed) {
  constexpr float kLargest = std::numeric_limits<float>::max();
#if defined(__SSE__)
  if (streamed) {  // (minps(a, b) is a < b ? a : b: std::min(b, a))
    for (size_t k = 0; k < n; k += 4) _mm_stream_ps(to + k, _mm_min_ps(_mm_set1_ps(kLargest), _mm_loadu_ps(from + k)));
    return;
  }
#endif
  for (size_t k = 0; k < n; ++k) to[k] = std::min(from[k], kLargest);
}
inline void end_streamed_rows() {
#if defined(__SSE__)
  _mm_sfence();  // (the streamed rows reach memory before the frame is done)
#endif
}

}  // namespace lumen

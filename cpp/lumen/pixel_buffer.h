// An image's floats, which the renderer allocates without filling them first.
#pragma once
#include <cstddef>
#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace lumen {

// An allocator whose vectors leave new elements uninitialised (resize(n) does not fill them):
// the renderer writes every pixel, and a 1024² frame's 12 MB took 2 ms to fill with zeros first.
// Its memory starts on a cache line (kPixelAlignment), as do a frame's tile rows at 1 spp: they
// are written whole, past the caches (shading.cpp's resolve).
inline constexpr size_t kPixelAlignment = 64;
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
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(kPixelAlignment)));
  }
  void deallocate(T* p, size_t n) { ::operator delete(p, n * sizeof(T), std::align_val_t(kPixelAlignment)); }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    if constexpr (sizeof...(Args) == 0) ::new (static_cast<void*>(p)) U;
    else ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
using PixelBuffer = std::vector<float, UninitialisedAllocator<float>>;

}  // namespace lumen

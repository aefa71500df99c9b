// An image's floats, which the renderer allocates without filling them first.
#pragma once
#include <memory>
#include <utility>
#include <vector>

namespace lumen {

// An allocator whose vectors leave new elements uninitialised (resize(n) does not fill them):
// the renderer writes every pixel, and a 1024² frame's 12 MB took 2 ms to fill with zeros first.
template <class T>
struct UninitialisedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  UninitialisedAllocator() = default;
  template <class U>
  UninitialisedAllocator(const UninitialisedAllocator<U>&) {}
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    if constexpr (sizeof...(Args) == 0) ::new (static_cast<void*>(p)) U;
    else ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
using PixelBuffer = std::vector<float, UninitialisedAllocator<float>>;

}  // namespace lumen

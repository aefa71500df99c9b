// The frame-sized pixel block kept for the next frame of its size (pixel_buffer.h).
#include "lumen/pixel_buffer.h"

#include <mutex>
#include <utility>

namespace lumen {

namespace {

struct KeptBlock {
  std::mutex mutex;
  void* block = nullptr;
  size_t bytes = 0;
};

// Never destroyed: an image may be freed after static destruction (a numpy array the
// interpreter drops at exit). The kept block stays reachable, and the system takes it back.
KeptBlock& kept_block() {
  static KeptBlock* kept = new KeptBlock;
  return *kept;
}

void* new_pixels(size_t bytes) { return ::operator new(bytes, std::align_val_t(kPixelAlignment)); }
void delete_pixels(void* block, size_t bytes) { ::operator delete(block, bytes, std::align_val_t(kPixelAlignment)); }

}  // namespace

void* allocate_pixels(size_t bytes) {
  if (bytes < kRecycledPixelBytes) return new_pixels(bytes);
  KeptBlock& kept = kept_block();
  {
    std::lock_guard<std::mutex> lock(kept.mutex);
    void* block = std::exchange(kept.block, nullptr);
    const size_t kept_bytes = std::exchange(kept.bytes, 0);
    if (block && kept_bytes == bytes) return block;
    if (block) delete_pixels(block, kept_bytes);
  }
  return new_pixels(bytes);
}

void free_pixels(void* block, size_t bytes) {
  if (block == nullptr) return;
  if (bytes >= kRecycledPixelBytes) {
    KeptBlock& kept = kept_block();
    std::lock_guard<std::mutex> lock(kept.mutex);
    if (!kept.block) {
      kept.block = block, kept.bytes = bytes;
      return;
    }
  }
  delete_pixels(block, bytes);
}

size_t kept_pixel_bytes() {
  KeptBlock& kept = kept_block();
  std::lock_guard<std::mutex> lock(kept.mutex);
  return kept.bytes;
}

}  // namespace lumen

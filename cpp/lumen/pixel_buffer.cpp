// Frame-sized pixel blocks kept for the next frame of the same size (pixel_buffer.h).
#include "lumen/pixel_buffer.h"

#include <mutex>

namespace lumen {

namespace {

struct KeptBlocks {
  std::mutex mutex;
  void* block[kKeptPixelBlocks] = {};
  size_t bytes[kKeptPixelBlocks] = {};
  int count = 0;
};

// Never destroyed: an image may be freed after static destruction (a numpy array the
// interpreter drops at exit). The kept blocks stay reachable, and the system takes them back.
KeptBlocks& kept_blocks() {
  static KeptBlocks* kept = new KeptBlocks;
  return *kept;
}

void* new_pixels(size_t bytes) { return ::operator new(bytes, std::align_val_t(kPixelAlignment)); }
void delete_pixels(void* block, size_t bytes) { ::operator delete(block, bytes, std::align_val_t(kPixelAlignment)); }

}  // namespace

void* allocate_pixels(size_t bytes) {
  if (bytes < kRecycledPixelBytes) return new_pixels(bytes);
  KeptBlocks& kept = kept_blocks();
  {
    std::lock_guard<std::mutex> lock(kept.mutex);
    for (int i = kept.count - 1; i >= 0; --i) {  // (the last kept first: its pages are the warmest)
      if (kept.bytes[i] != bytes) continue;
      void* block = kept.block[i];
      for (int j = i + 1; j < kept.count; ++j) kept.block[j - 1] = kept.block[j], kept.bytes[j - 1] = kept.bytes[j];
      --kept.count;
      return block;
    }
    for (int i = 0; i < kept.count; ++i) delete_pixels(kept.block[i], kept.bytes[i]);
    kept.count = 0;
  }
  return new_pixels(bytes);
}

void free_pixels(void* block, size_t bytes) {
  if (block == nullptr) return;
  if (bytes >= kRecycledPixelBytes) {
    KeptBlocks& kept = kept_blocks();
    std::lock_guard<std::mutex> lock(kept.mutex);
    if (kept.count < kKeptPixelBlocks) {
      kept.block[kept.count] = block;
      kept.bytes[kept.count] = bytes;
      ++kept.count;
      return;
    }
  }
  delete_pixels(block, bytes);
}

size_t kept_pixel_bytes() {
  KeptBlocks& kept = kept_blocks();
  std::lock_guard<std::mutex> lock(kept.mutex);
  size_t total = 0;
  for (int i = 0; i < kept.count; ++i) total += kept.bytes[i];
  return total;
}

}  // namespace lumen

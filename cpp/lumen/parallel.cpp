#include "parallel.h"

#include <map>
#include <memory>
#include <mutex>

namespace lumen {

tbb::task_arena& arena_of(int threads) {
  static std::mutex mutex;
  // (never destroyed: TBB's workers may outlive the statics at exit)
  static auto* arenas = new std::map<int, std::unique_ptr<tbb::task_arena>>();
  std::lock_guard<std::mutex> lock(mutex);
  auto& a = (*arenas)[threads];
  if (!a) a = std::make_unique<tbb::task_arena>(threads);
  return *a;
}

}  // namespace lumen

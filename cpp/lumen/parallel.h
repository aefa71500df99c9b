// A fork-join loop over [0, count) on TBB's worker threads (the caller's among them), which stay
// alive between calls: a std::thread took 12-80 µs to start on the development machine, a kept
// arena's loop 1 µs, and a small frame runs several loops. Which thread runs an item never
// changes the result: items write disjoint outputs. The first exception thrown by an item is
// rethrown (the other items may or may not have run). Items go to the threads in ranges, as
// TBB's auto partitioner splits them (a task each cost a frame of 1024 tiles 2%).
#pragma once
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>

namespace lumen {

int resolve_thread_count(int requested);  // 0: all cores

// The arena of `threads` slots (the caller's thread and threads - 1 of TBB's workers), one per
// count for the life of the process.
tbb::task_arena& arena_of(int threads);

template <class Fn>  // fn(size_t item, int thread_index), thread_index in [0, threads)
void parallel_for(size_t count, int threads, Fn&& fn) {
  if (count == 0) return;
  threads = int(std::min<size_t>(size_t(std::max(threads, 1)), count));
  if (threads == 1) {
    for (size_t i = 0; i < count; ++i) fn(i, 0);
    return;
  }
  arena_of(threads).execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, count, 1),
        [&](const tbb::blocked_range<size_t>& r) {
          const int t = tbb::this_task_arena::current_thread_index();
          for (size_t i = r.begin(); i != r.end(); ++i) fn(i, t);
        },
        tbb::auto_partitioner());
  });
}

}  // namespace lumen

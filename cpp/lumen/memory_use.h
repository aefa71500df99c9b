// The heap memory that containers hold (their capacity, not their size), for the report of what
// a render keeps between frames (RenderStats::bytes_*).
#pragma once
#include <cstddef>

namespace lumen {

template <class... Containers>
size_t heap_bytes(const Containers&... c) {
  return (size_t(0) + ... + (c.capacity() * sizeof(typename Containers::value_type)));
}

}  // namespace lumen

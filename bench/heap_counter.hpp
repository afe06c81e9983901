// Heap allocations through operator new so far in this process (see heap_counter.cpp).
#pragma once

#include <cstdint>

namespace tasc::bench {
std::uint64_t heap_allocations();
}  // namespace tasc::bench

#pragma once
// Counts every allocation through the global operator new, which tests/allocation_counter.cpp
// replaces: a test executable that links it counts allocations of all of its code, so only
// the allocation tests (an executable of their own each) link it.

#include <cstddef>

namespace rimu::test {

// Allocations through operator new since the program started.
std::size_t allocation_count();

}  // namespace rimu::test

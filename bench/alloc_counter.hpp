// Counts every operator new of the benchmark process (the replacement operators are in
// alloc_counter.cpp, a translation unit of their own so that no caller sees free() paired
// with new). A step that allocates shows a non-zero allocations_per_step counter.
#pragma once
#include <cstdint>

namespace bedload::bench {

// operator new calls (every form) since the process started.
std::uint64_t allocations();

}  // namespace bedload::bench

// A software prefetch the optimiser keeps. Contacts and their statistics read a few
// fields of particles at scattered indices; at N >= 1e5 each is a cache miss unless its
// line is requested a few items ahead. GCC 12's dead-code pass drops __builtin_prefetch
// calls when a function holds more than a few of them (checked with objdump), so on
// x86-64 this is the instruction itself.
#pragma once

namespace bedload {

inline void prefetch(const void* p) {
#if defined(__x86_64__)
    asm volatile("prefetcht0 %0" : : "m"(*static_cast<const char*>(p)));
#else
    __builtin_prefetch(p);
#endif
}

}  // namespace bedload

// Tile fusion's state for one step (contact_tiles.cpp): tile t is the sorted places
// [cuts[t], cuts[t + 1]) (the last wraps around to cuts[0]), its particles in the slots
// [begin[t], ready[t]). A tile whose slots lie in one thread's part of the pass is that
// thread's, and runs in its lane once the thread's pass has reached ready[t]; the others,
// on the seams between the threads' parts, run in lane 0 after the pass.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/contact_queue.hpp"

namespace bedload {

struct ContactTiles {
    std::vector<std::uint32_t> cuts, begin, ready, owner;
    // Each thread's tiles by readiness, thread after thread, then the seam tiles:
    // thread t's are run_order[group[t], group[t + 1]).
    std::vector<std::uint32_t> run_order;
    std::vector<std::size_t> group;
    struct Thread {
        // Its pass's bed candidates (the scheduler's found_[thread]) listed per tile:
        // heads and links.
        std::vector<std::uint32_t> bed_head, bed_tail, bed_link;
        std::vector<Candidate> found;  // a tile's pair candidates
        std::size_t next = 0, bucketed = 0;
        double seen = 0;     // the largest excursion of its pass so far
        double seconds = 0;  // spent in its tiles
        bool failed = false;
    };
    std::vector<Thread> threads;
    double bound = 0;  // the excursions assumed
    bool active = false;

    bool failed() const {
        for (const Thread& t : threads)
            if (t.failed) return true;
        return false;
    }
    // The tile of a sorted place: before the first cut, the last tile's.
    std::size_t tile_of(std::uint32_t place) const;
    // Sizes the lists for n particles on `threads` threads in tiles of `places`.
    void reserve(std::size_t n, std::size_t threads, std::size_t places, std::size_t contacts);
};

}  // namespace bedload

// The pair sweep's pieces shared by its passes (pair_sweep.cpp) and the lanes' cuts
// (contact_lanes.cpp): the reach of a chord along the broad phase's sorted order, the
// branch-free test of a pair of places, and each thread's scratch.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "engine/parallel.hpp"

namespace bedload {

// Partners sought by offset in vector passes (the sweep by offset), at most this many
// places ahead of each place; farther ones one place at a time.
inline constexpr std::size_t kSweepOffsets = 16;

// Per thread, one chunk of places or particles: the sweep's reach and the places (or
// particles) that a branch-free first pass picked out for the scalar work.
struct SweepScratch {
    std::vector<double> reach_hi;
    std::vector<std::uint32_t> picked;
    // What a pair test reads of the places [first, first + width + kSweepOffsets), in
    // place order: the vector passes read them without gathers.
    std::vector<double> place_x_end, place_y, place_y_end;
    std::vector<std::uint8_t> place_live, near;
    void size_for_chunks() {
        reach_hi.resize(kChunk);
        picked.resize(kChunk);
        for (auto* a : {&place_x_end, &place_y, &place_y_end}) a->resize(kChunk + kSweepOffsets);
        place_live.resize(kChunk + kSweepOffsets);
        near.resize(kChunk + 8);  // whole words of flags (the sweep by offset)
    }
    // The largest x_start - x_end among the chords of this thread's chunks this step:
    // how far upstream a chord may start a partner's range (the sweep's reach).
    double upstream = 0.0;
    std::uint64_t chunks_by_offset = 0, places_past_offsets = 0;  // the sweep by offset
};

// The largest x a chord from x_start to x_end can touch another particle at: the
// sweep's reach ahead of a sorted place (the vector pass and its fallback share it).
[[gnu::always_inline]] inline double reach_ahead(double x_start, double x_end, double reach) {
    return std::max(x_start, x_end) + reach;
}

// One member of a pair the sweep tests: its sorted key (start x), its chord's end, and
// the x range it sweeps.
struct SweptSide {
    double key, x_end, y, y_end, lo, hi;
};

// The sweep's tests of a pair of places within reach, b on its image `shift` ahead: the
// x ranges come within d; for chords the swept heights too, and in paper timing
// schedule_pair's end test, with a margin for its rounding (a filter only: schedule_pair
// decides). `overlap_gap2` is the pair's squared gap when it overlaps at the start, else
// inf. All are evaluated and joined without branches: each is a coin toss for the pairs
// swept, and a mispredicted branch costs more than the rest of the test.
[[gnu::always_inline]] inline bool swept_pair_near(const SweptSide& a, const SweptSide& b,
                                                   double shift, bool live, bool chords, bool paper,
                                                   double d, double& overlap_gap2) {
    constexpr double end_margin = 1.0 + 1e-6;  // x + (x_end - x) is x_end to an ulp of x
    const double dx = a.key - b.key - shift, dy = a.y - b.y;
    const double gap2 = dx * dx + dy * dy;
    const bool overlapping = live & (b.key + shift - a.key < d) & (gap2 < d * d);
    overlap_gap2 = overlapping ? gap2 : std::numeric_limits<double>::infinity();
    bool near = live & !(b.lo + shift > a.hi + d) & !(a.lo > b.hi + shift + d);
    if (chords) {
        const bool y_near = !(std::min(b.y, b.y_end) > std::max(a.y, a.y_end) + d) &
                            !(std::min(a.y, a.y_end) > std::max(b.y, b.y_end) + d);
        const double ex = a.x_end - b.x_end - shift, ey = a.y_end - b.y_end;
        const bool ends_near = !paper | (ex * ex + ey * ey < end_margin * d * d);
        near = near & y_near & ends_near;
    }
    return near;
}

}  // namespace bedload

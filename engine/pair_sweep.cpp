// The pair sweep: the pair candidates before any contact, found along the broad phase's
// sorted order (broad_phase.hpp). In a dilute layer most places have no one within reach
// ahead, and only the places picked by a branch-free pass are swept, one at a time; a
// dense chunk (a quarter picked or more) goes by offset, in vector passes (see
// docs/performance.md, "The sweep by offset, for dense chunks").
#include <cmath>
#include <cstring>
#include <limits>

#include "engine/parallel.hpp"
#include "engine/scheduler.hpp"

namespace bedload {

void ContactScheduler::find_pair_candidates(const ParticleArrays& s) {
    if (!pairs_on_) return;
    // The residual overlap left by the previous step (a check of the run) is measured on
    // the same sweep, at the start positions.
    const double upstream = pass_upstream();
    counters_.max_overlap = max_over_chunks(
        s.size(), counters_.max_overlap,
        [&](std::size_t first, std::size_t last) {
            return sweep_places(s, first, last, max_excursion_, upstream,
                                scratch_[std::size_t(thread_id())],
                                found_[std::size_t(thread_id())]);
        },
        Share::balanced);
}

template <class Pair>
[[gnu::noinline]] std::size_t ContactScheduler::sweep_by_offset(
    const ParticleArrays& s, std::size_t first, std::size_t width, SweepScratch& sc,
    std::vector<Candidate>& found, double& closest, Pair&& pair) const {
    // A vector pass per offset o tests every place against the one o places ahead, on
    // place-ordered copies of what the test reads (no gather in the pass, no branch per
    // pair). A place's partners are the places ahead of it up to the first out of reach
    // (the keys are sorted), so its last in-reach offset ends its sweep. Past
    // kSweepOffsets, or once few places still have partners, the rest go one place at a
    // time. The order in which pairs are found does not matter: the candidates are
    // ordered by (r, kind, numbers) alone.
    const double d = physics_.d;
    const PairSet no_pairs_done;
    const std::uint32_t* __restrict place_order = broad_.order().data() + first;
    const double* __restrict place_key = broad_.keys().data() + first;
    const double* __restrict xe = s.x_end.data();
    const double* __restrict y = s.y.data();
    const double* __restrict ye = s.y_end.data();
    const std::uint8_t* __restrict resting = s.resting.data();
    const double* __restrict hi = sc.reach_hi.data();
    std::uint32_t* __restrict picked = sc.picked.data();
    const std::size_t n = s.size();
    constexpr std::size_t offsets = kSweepOffsets;
    // The places whose partners up to offsets + 1 ahead all lie before the end of the
    // order; the last few places of the order are swept one at a time (images).
    const std::size_t width_v =
        n > first + offsets + 1 ? std::min(width, n - first - (offsets + 1)) : 0;
    if (width_v == 0) return 0;
    std::size_t next_offset = 1;  // the first offset no vector pass covered
    double* __restrict pxe = sc.place_x_end.data();
    double* __restrict py = sc.place_y.data();
    double* __restrict pye = sc.place_y_end.data();
    std::uint8_t* __restrict live = sc.place_live.data();
    std::uint8_t* __restrict near = sc.near.data();
    const std::size_t span = width_v + offsets;
#pragma omp simd
    for (std::size_t c = 0; c < span; ++c) {
        const std::uint32_t i = place_order[c];
        pxe[c] = xe[i];
        py[c] = y[i];
        pye[c] = ye[i];
    }
    for (std::size_t c = 0; c < span; ++c) live[c] = resting[place_order[c]] == 0;
    std::memset(near + width_v, 0, 8);  // the last word's flags past width_v
    const bool paper = paper_mode_;
    double nearest = closest;
    for (std::size_t o = 1; o <= offsets; ++o) {
        next_offset = o + 1;
        double remaining = 0.0;  // places with partners past o (a double: GCC 12)
#pragma omp simd reduction(min : nearest) reduction(+ : remaining)
        for (std::size_t c = 0; c < width_v; ++c) {
            const std::size_t m = c + o;
            const bool in_reach = place_key[m] <= hi[c];
            const bool both = in_reach & (live[c] != 0) & (live[m] != 0);
            const SweptSide a{place_key[c],
                              pxe[c],
                              py[c],
                              pye[c],
                              std::min(place_key[c], pxe[c]),
                              std::max(place_key[c], pxe[c])};
            const SweptSide b{place_key[m],
                              pxe[m],
                              py[m],
                              pye[m],
                              std::min(place_key[m], pxe[m]),
                              std::max(place_key[m], pxe[m])};
            double gap2;
            near[c] = swept_pair_near(a, b, 0.0, both, true, paper, d, gap2);
            nearest = std::min(nearest, gap2);
            remaining += (live[c] != 0) & (place_key[m + 1] <= hi[c]) ? 1.0 : 0.0;
        }
        // The near places, eight flags at a time: most words are all zero.
        std::size_t pairs = 0;
        for (std::size_t c = 0; c < width_v; c += 8) {
            std::uint64_t flags;
            std::memcpy(&flags, near + c, sizeof flags);
            for (; flags != 0; flags &= flags - 1)
                picked[pairs++] = std::uint32_t(c + std::size_t(__builtin_ctzll(flags)) / 8);
        }
        for (std::size_t q = 0; q < pairs; ++q)
            schedule_pair(s, no_pairs_done, place_order[picked[q]], place_order[picked[q] + o],
                          found);
        if (remaining * 8.0 < double(width_v)) break;  // few: one at a time
    }
    closest = nearest;
    // The places with partners past the last vector pass.
    std::size_t rest = 0;
    for (std::size_t c = 0; c < width_v; ++c) {
        picked[rest] = std::uint32_t(c);
        rest += (live[c] != 0) & (place_key[c + next_offset] <= hi[c]);
    }
    ++sc.chunks_by_offset;
    sc.places_past_offsets += rest;
    for (std::size_t q = 0; q < rest; ++q) {
        const std::size_t k = first + picked[q];
        broad_.sweep_from(k, hi[picked[q]], pair, k + next_offset);
    }
    return width_v;
}

template <class Visit>
[[gnu::always_inline]] inline void ContactScheduler::sweep_chords(
    const ParticleArrays& s, std::size_t first, std::size_t last, double excursion, double upstream,
    SweepScratch& sc, std::vector<Candidate>& found, double& closest, Visit& visit) const {
    // No particle has a record yet: every path is its chord, and x_start is the sorted
    // key, so the sweep reads only the keys and x_end. A partner's range starts at most
    // `upstream` behind its key, so a place need look no further ahead than its own
    // range's end plus d and that: most chords go downstream, and the largest excursion
    // either way would look ahead one more excursion.
    constexpr double inf = std::numeric_limits<double>::infinity();
    const std::uint32_t* order = broad_.order().data();
    const double* keys = broad_.keys().data();
    const double* __restrict xe = s.x_end.data();
    const std::uint8_t* __restrict resting = s.resting.data();
    const double chord_reach = physics_.d + upstream;
    const auto pair = [&](std::size_t k, std::size_t m, double shift)
        __attribute__((always_inline)) {
        const std::uint32_t i = order[k], j = order[m];
        visit(k, m, shift, std::min(keys[k], xe[i]), std::max(keys[k], xe[i]),
              std::min(keys[m], xe[j]), std::max(keys[m], xe[j]), true);
    };
    const auto limit = [&](std::size_t k) {
        const std::uint32_t i = order[k];
        return resting[i] ? -inf : reach_ahead(keys[k], xe[i], chord_reach);
    };
    if (broad_.sweeps_all(physics_.d + 2.0 * excursion)) {
        broad_.sweep_pairs(first, last, physics_.d + 2.0 * excursion, limit, pair);
        return;
    }
    // A vector pass computes every reach, and a branch-free pass picks the places whose
    // next neighbour lies within it. In a dilute layer most places have no one within
    // reach ahead, and only the picked ones are swept, one at a time. In a dense one (a
    // quarter picked or more) the chunk goes by offset instead (sweep_by_offset).
    double* __restrict hi = sc.reach_hi.data();
    std::uint32_t* __restrict picked = sc.picked.data();
    const std::size_t width = last - first;
    const std::uint32_t* __restrict place_order = order + first;
    const double* __restrict place_key = keys + first;
    const double reach_c = chord_reach;
#pragma omp simd
    for (std::size_t c = 0; c < width; ++c)
        hi[c] = reach_ahead(place_key[c], xe[place_order[c]], reach_c);
    // The pick reads two arrays in order; resting particles, which sweep no one (and are
    // skipped as partners), are left out after it: they are few.
    std::size_t count = 0;
    const std::size_t inner = std::min(last, s.size() - 1);
    const double* __restrict next_key = keys + 1;
    for (std::size_t k = first; k < inner; ++k) {
        picked[count] = std::uint32_t(k);
        count += next_key[k] <= hi[k - first];
    }
    // The last place: its next is an image.
    for (std::size_t k = inner; k < last; ++k) {
        picked[count] = std::uint32_t(k);
        count += broad_.next_key(k) <= hi[k - first];
    }
    if (4 * count < width || !options_.sweep_by_offset) {
        for (std::size_t c = 0; c < count; ++c)
            if (!resting[order[picked[c]]])
                broad_.sweep_from(picked[c], hi[picked[c] - first], pair);
        return;
    }
    const std::size_t swept = sweep_by_offset(s, first, width, sc, found, closest, pair);
    // The last places of the order: their partners may be images.
    for (std::size_t k = first + swept; k < last; ++k)
        if (broad_.next_key(k) <= hi[k - first] && !resting[order[k]])
            broad_.sweep_from(k, hi[k - first], pair);
}

double ContactScheduler::sweep_places(const ParticleArrays& s, std::size_t first, std::size_t last,
                                      double excursion, double upstream, SweepScratch& sc,
                                      std::vector<Candidate>& found) const {
    const double d = physics_.d;
    const std::uint32_t* order = broad_.order().data();
    const double* keys = broad_.keys().data();
    constexpr double inf = std::numeric_limits<double>::infinity();
    const PairSet no_pairs_done;  // no collision yet this step
    // The residual overlap from the closest overlapping pair: d - sqrt(g) falls as g
    // grows, in rounded arithmetic too, so one square root gives the largest (not one a
    // pair: in dense flows every place meets a few).
    double closest = inf;
    const double* __restrict xe = s.x_end.data();
    const double* __restrict y = s.y.data();
    const double* __restrict ye = s.y_end.data();
    const std::uint8_t* __restrict resting = s.resting.data();
    // A pair of places within reach, with its particles' swept x ranges: the residual
    // overlap at the start, then the candidate's tests (swept_pair_near). Resting
    // particles are no one's partners.
    const auto visit = [&](std::size_t k, std::size_t m, double shift, double lo_i, double hi_i,
                           double lo_j, double hi_j, bool chords) __attribute__((always_inline)) {
        const std::uint32_t i = order[k], j = order[m];
        const bool live = (resting[i] | resting[j]) == 0;
        double gap2;
        const bool near = swept_pair_near(SweptSide{keys[k], xe[i], y[i], ye[i], lo_i, hi_i},
                                          SweptSide{keys[m], xe[j], y[j], ye[j], lo_j, hi_j}, shift,
                                          live, chords, paper_mode_, d, gap2);
        closest = std::min(closest, gap2);
        if (near) schedule_pair(s, no_pairs_done, i, j, found);
    };
    if (!dense_mode_) {
        sweep_chords(s, first, last, excursion, upstream, sc, found, closest, visit);
    } else {
        // Dense timing: every path is a record, none a chord.
        const double reach = d + excursion;
        broad_.sweep_pairs(
            first, last, d + 2.0 * excursion,
            [&](std::size_t k) {
                const std::uint32_t i = order[k];
                return s.resting[i] ? -inf : hull_hi(s, i) + reach;
            },
            [&](std::size_t k, std::size_t m, double shift) {
                const std::uint32_t i = order[k], j = order[m];
                visit(k, m, shift, hull_lo(s, i), hull_hi(s, i), hull_lo(s, j), hull_hi(s, j),
                      false);
            });
    }
    return closest < inf ? d - std::sqrt(closest) : 0.0;
}

}  // namespace bedload

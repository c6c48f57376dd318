// Tile fusion: at large N (ContactOptions::fuse_min) each tile's contacts run as soon as
// the integrator's pass has moved all of the tile's particles, while their lines are
// still in cache, instead of after the whole pass in time order across the domain. The
// tiles are lanes (contact_lanes.cpp), run one after another in each thread's part of
// the pass: resolve() checks that they stayed apart, as it checks the lanes, and undoes
// them and runs the step's contacts after the pass if not. Bitwise the same either way,
// on any thread count (see docs/performance.md, "Tile fusion: contacts inside the
// integrator's pass").
#include "engine/contact_tiles.hpp"

#include <algorithm>
#include <limits>

#include "engine/parallel.hpp"
#include "engine/scheduler.hpp"
#include "engine/sort_by_fraction.hpp"
#include "engine/stopwatch.hpp"

namespace bedload {

namespace {
constexpr std::uint32_t kNoCandidate = ~std::uint32_t(0);
// The tiles' bound on this step's excursions in x, over the last step's: the velocities
// change little in a step, and a bound passed only costs a step run again after the pass.
constexpr double kTileBoundMargin = 1.5;
}  // namespace

void ContactTiles::reserve(std::size_t n, std::size_t thread_count, std::size_t places,
                           std::size_t contacts) {
    const std::size_t tiles = std::max<std::size_t>(2, n / places);
    for (auto* a : {&cuts, &begin, &ready, &owner, &run_order}) a->reserve(tiles);
    group.reserve(thread_count + 1);
    threads.resize(thread_count);
    for (Thread& own : threads) {
        own.bed_head.reserve(tiles);
        own.bed_tail.reserve(tiles);
        own.bed_link.reserve(contacts);
        own.found.reserve(contacts / thread_count);
    }
}

std::size_t ContactTiles::tile_of(std::uint32_t place) const {
    const auto above =
        std::size_t(std::upper_bound(cuts.begin(), cuts.end(), place) - cuts.begin());
    return above == 0 ? cuts.size() - 1 : above - 1;
}

bool ContactScheduler::cut_tiles(const ParticleArrays& s) {
    const std::size_t n = s.size(), threads = std::size_t(max_threads());
    if (!options_.tile_fusion || n < options_.fuse_min || !pairs_on_ || dense_mode_ ||
        broad_.all_pairs() || broad_.size() != n || !(last_pass_excursion_ > 0.0) || threads > 32 ||
        n < kParallelMin)  // (below it the pass is not split into threads' parts)
        return false;
    ContactTiles& T = tiles_;
    T.bound = kTileBoundMargin * last_pass_excursion_;
    // A cut is a gap in the start x wider than d and two excursions: no chord reaches
    // across it, and no pair is swept across it (the pass checks the bound).
    const double gap = physics_.d + 2.0 * T.bound;
    if (broad_.sweeps_all(gap)) return false;
    const double* keys = broad_.keys().data();
    const double before_first = periodic_.enabled ? keys[n - 1] - periodic_.length
                                                  : -std::numeric_limits<double>::infinity();
    const std::size_t count = std::max<std::size_t>(2, n / options_.tile_places);
    T.cuts.clear();
    for (std::size_t t = 0; t < count; ++t) {
        std::size_t place = t * n / count;
        const std::size_t end = std::min(n, place + n / (4 * count) + 1);
        while (place < end && !(keys[place] - (place > 0 ? keys[place - 1] : before_first) > gap))
            ++place;
        if (place == end || (t > 0 && place <= T.cuts.back())) return false;
        T.cuts.push_back(std::uint32_t(place));
    }
    assign_tiles(n, threads);
    active_lanes_ = threads;
    for (std::size_t l = 0; l < threads; ++l) {
        lanes_[l].max_excursion = lanes_[l].max_upstream = T.bound;
        lanes_[l].overlap = 0.0;
        lanes_[l].run_starts.clear();
    }
    undoable_ = true;
    return true;
}

void ContactScheduler::assign_tiles(std::size_t n, std::size_t threads) {
    ContactTiles& T = tiles_;
    const std::size_t count = T.cuts.size();
    // Each tile's slots, taken over the whole chunks of places it overlaps (the broad
    // phase keeps them). The storage is sorted into this order every few steps, so a
    // tile's slots are nearly its places.
    const auto slots = [&](std::size_t first, std::size_t last, std::uint32_t& lo,
                           std::uint32_t& hi) {
        if (first < last)
            for (std::size_t c = first / kChunk; c <= (last - 1) / kChunk; ++c) {
                lo = std::min(lo, broad_.slots_begin(c));
                hi = std::max(hi, broad_.slots_end(c));
            }
    };
    T.begin.assign(count, ~std::uint32_t(0));
    T.ready.assign(count, 0);
    for (std::size_t t = 0; t + 1 < count; ++t)
        slots(T.cuts[t], T.cuts[t + 1], T.begin[t], T.ready[t]);
    slots(T.cuts[count - 1], n, T.begin[count - 1], T.ready[count - 1]);
    slots(0, T.cuts[0], T.begin[count - 1], T.ready[count - 1]);
    // Whose each tile is: the thread whose part of the pass (max_over_chunks's) holds all
    // its slots, else none (`threads`: a seam tile).
    T.owner.resize(count);
    for (std::size_t t = 0; t < count; ++t) {
        T.owner[t] = std::uint32_t(threads);
        for (std::size_t k = 0; k < threads; ++k)
            if (T.begin[t] >= first_chunk(k, threads, n) * kChunk &&
                T.ready[t] <= std::min(n, first_chunk(k + 1, threads, n) * kChunk))
                T.owner[t] = std::uint32_t(k);
    }
    // By owner, then readiness (the seam tiles last).
    T.run_order.resize(count);
    for (std::size_t t = 0; t < count; ++t) T.run_order[t] = std::uint32_t(t);
    std::sort(T.run_order.begin(), T.run_order.end(), [&](std::uint32_t a, std::uint32_t b) {
        if (T.owner[a] != T.owner[b]) return T.owner[a] < T.owner[b];
        return T.ready[a] < T.ready[b] || (T.ready[a] == T.ready[b] && a < b);
    });
    T.group.assign(threads + 1, count);  // group[k]: the first of owner k's tiles
    for (std::size_t k = count; k-- > 0;) T.group[T.owner[T.run_order[k]]] = k;
    for (std::size_t k = threads; k-- > 0;) T.group[k] = std::min(T.group[k], T.group[k + 1]);
    if (T.threads.size() < threads) T.threads.resize(threads);
    for (std::size_t k = 0; k < threads; ++k) {
        ContactTiles::Thread& own = T.threads[k];
        own.bed_head.assign(count, kNoCandidate);
        own.bed_tail.assign(count, kNoCandidate);
        own.bed_link.clear();
        own.next = T.group[k];
        own.bucketed = 0;
        own.seen = own.seconds = 0.0;
        own.failed = false;
    }
    for (std::size_t k = threads; k < T.threads.size(); ++k) T.threads[k].failed = false;
}

double ContactScheduler::fused_seconds() const {
    double longest = 0.0;
    for (const ContactTiles::Thread& own : tiles_.threads) longest = std::max(longest, own.seconds);
    return longest;
}

void ContactScheduler::after_chunk(ParticleArrays& s, std::size_t last, double excursion) {
    ContactTiles& T = tiles_;
    if (!T.active) return;
    const auto thread = std::size_t(thread_id());
    ContactTiles::Thread& own = T.threads[thread];
    if (own.failed) return;
    own.seen = std::max(own.seen, excursion);
    if (own.seen > T.bound) {  // the bound failed: the step's contacts run after the pass
        own.failed = true;
        return;
    }
    // The chunk's bed candidates, each onto its tile's list. They come in slot order, and
    // the slots nearly in the tiles' order: most are in the tile of the one before.
    const std::vector<Candidate>& found = found_[thread];
    const std::size_t count = T.cuts.size();
    own.bed_link.resize(found.size());
    std::size_t t = count - 1;
    for (; own.bucketed < found.size(); ++own.bucketed) {
        const std::uint32_t place = broad_.place(found[own.bucketed].i);
        if (!(t + 1 < count && place >= T.cuts[t] && place < T.cuts[t + 1])) t = T.tile_of(place);
        const auto k = std::uint32_t(own.bucketed);
        own.bed_link[k] = kNoCandidate;
        (own.bed_head[t] == kNoCandidate ? own.bed_head[t] : own.bed_link[own.bed_tail[t]]) = k;
        own.bed_tail[t] = k;
    }
    const std::size_t end = T.group[thread + 1];
    if (own.next == end || T.ready[T.run_order[own.next]] > last) return;
    const auto t_start = Clock::now();
    ContactLane& L = lanes_[thread];
    while (own.next < end && T.ready[T.run_order[own.next]] <= last) {
        run_tile(s, T.run_order[own.next++], L, own, scratch_[thread]);
        if (L.conflict) {
            own.failed = true;
            break;
        }
    }
    own.seconds += seconds_since(t_start);
}

void ContactScheduler::collect_tile_bed_candidates(std::size_t tile, ContactLane& L) const {
    // The pass's bed candidates of the tile's particles: one thread's, or on a seam both.
    for (std::size_t k = 0; k < active_lanes_; ++k) {
        const ContactTiles::Thread& by = tiles_.threads[k];
        const std::vector<Candidate>& bed = found_[k];
        for (std::uint32_t c = by.bed_head[tile]; c != kNoCandidate; c = by.bed_link[c])
            L.add_initial(bed[c]);
    }
}

void ContactScheduler::run_tile(ParticleArrays& s, std::size_t tile, ContactLane& L,
                                ContactTiles::Thread& own, SweepScratch& scratch) {
    ContactTiles& T = tiles_;
    const std::size_t count = T.cuts.size(), n = s.size();
    L.first_place = T.cuts[tile];
    L.last_place = T.cuts[(tile + 1) % count];
    L.pool.clear();
    L.initial.clear();
    L.heap.clear();
    L.initial_next = 0;
    collect_tile_bed_candidates(tile, L);
    // The tile's pair candidates: the pass's sweep, over the tile's places only. The pass
    // has not ended, so the excursions' bound bounds the upstream reach too.
    own.found.clear();
    const auto sweep = [&](std::size_t first, std::size_t last) {
        for (std::size_t c = first; c < last; c += kChunk)
            L.overlap = std::max(L.overlap, sweep_places(s, c, std::min(last, c + kChunk), T.bound,
                                                         T.bound, scratch, own.found));
    };
    if (tile + 1 < count) {
        sweep(T.cuts[tile], T.cuts[tile + 1]);
    } else {
        sweep(T.cuts[tile], n);
        sweep(0, T.cuts[0]);
    }
    for (const Candidate& c : own.found) {
        if (!L.holds(broad_.place(c.i)) || !L.holds(broad_.place(c.j))) {
            L.conflict = true;  // a pair across the cut: the bound was too small
            return;
        }
        L.add_initial(c);
    }
    L.sort_initial();
    L.run_starts.push_back(std::uint32_t(L.events.size()));
    const std::size_t first_record = L.touched.size();
    run_lane(L, s);
    // While the tile's particles are in cache (after the pass they are far out of it).
    // Their records stay, for the check of the cuts.
    if (!L.conflict) write_back_records(L, s, first_record, true);
}

bool ContactScheduler::finish_tiles(ParticleArrays& s, double pass_excursion,
                                    std::vector<Event>& events) {
    ContactTiles& T = tiles_;
    T.active = false;
    const std::size_t threads = active_lanes_;
    pair_seconds_ += fused_seconds();
    // The seam tiles, in lane 0, now that every particle has moved.
    ContactTiles::Thread& first = T.threads[0];
    if (!T.failed())
        for (std::size_t k = T.group[threads]; k < T.run_order.size() && !first.failed; ++k) {
            run_tile(s, T.run_order[k], lanes_[0], first, scratch_[0]);
            first.failed = lanes_[0].conflict;
        }
    bool apart = !T.failed() && pass_excursion <= T.bound && !options_.force_undo;
    double excursion = pass_excursion;
    for (std::size_t l = 0; l < threads; ++l) {
        apart = apart && T.threads[l].next == T.group[l + 1];
        excursion = std::max(excursion, lanes_[l].max_excursion);
    }
    apart = apart && stayed_apart(s, T.cuts.data(), T.cuts.size(), excursion);
    if (!apart) {
        ++diagnostics_.fused_fallbacks;
        undo_lanes(s);
        active_lanes_ = 1;
        undoable_ = false;
        return false;
    }
    ++diagnostics_.fused_steps;
    written_back_ = true;
    merge_tile_events(events);
    undoable_ = false;
    return true;
}

void ContactScheduler::merge_tile_events(std::vector<Event>& events) {
    // The one lane's order is the tiles' runs of events merged by their heads' keys, as
    // the lanes' are. A run is not always sorted (a contact found after another can be
    // at the same r with a smaller key): merged by their heads, the runs give the order
    // of their running maxima, so each event is sorted by its run's largest key so far,
    // and then by its lane and place in the lane (a sort, not a merge through a heap,
    // whose branches are coin tosses).
    std::vector<ContactKey>& keys = lanes_[0].initial;  // the tiles' scratch, free now
    keys.clear();
    for (std::size_t l = 0; l < active_lanes_; ++l) {
        ContactLane& L = lanes_[l];
        counters_.max_overlap = std::max(counters_.max_overlap, L.overlap);
        L.run_starts.push_back(std::uint32_t(L.events.size()));
        for (std::size_t r = 0; r + 1 < L.run_starts.size(); ++r)
            for (std::size_t k = L.run_starts[r]; k < L.run_starts[r + 1]; ++k) {
                const ContactKey& key = L.event_keys[k];
                keys.push_back(k == L.run_starts[r] || key > keys.back() ? key : keys.back());
                keys.back().slot = std::uint32_t(l << kLaneShift | k);
            }
    }
    sort_by_fraction(
        keys, lanes_[0].sorted, lanes_[0].bucket_start, [](const ContactKey& k) { return k.r; },
        [](const ContactKey& a, const ContactKey& b) {
            return b > a || (!(a > b) && a.slot < b.slot);
        });
    const auto event = [&](std::uint32_t slot) -> const Event& {
        return lanes_[slot >> kLaneShift].events[slot & std::uint32_t(kIndexMask)];
    };
    // The events left the cache during the pass: each is requested a few ahead.
    constexpr std::size_t ahead = 8;
    for (std::size_t k = 0; k < keys.size(); ++k) {
        if (k + ahead < keys.size()) {
            const auto* e = reinterpret_cast<const char*>(&event(keys[k + ahead].slot));
            prefetch(e);
            prefetch(e + sizeof(Event) - 1);
        }
        events.push_back(event(keys[k].slot));
    }
}

}  // namespace bedload

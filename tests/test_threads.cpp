// Results do not depend on the OpenMP thread count (on 2 threads, results are
// bitwise-identical to the one-thread run), nor on the order of the
// particles in storage (storage_order.hpp). A group at table 1's density
// (8 particles per 0.2123 m) is stepped on 1 and on 2 threads from the same start; the
// states (x, y, u, v) must agree bit for bit and so must the contact counters and the
// event log. At large N the contacts run in tiles fused into the integrator's pass, one
// lane per thread (scheduler.hpp); their undo is checked by forcing every fused step to
// fall back to one lane after the pass.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "engine/rng.hpp"
#include "engine/simulation.hpp"
#include "tests/fixtures/table1_group.hpp"

using namespace bedload;

namespace {

struct Case {
    int n;
    CollisionTiming timing;
    int steps;
    bool dense = false;    // tau* = 1 and ten times the density: collisions in every lane
    bool periodic = true;  // periodic x, or a domain with open ends
};

void PrintTo(const Case& c, std::ostream* os) {
    *os << "N = " << c.n << ", " << to_string(c.timing) << " timing, " << c.steps << " steps"
        << (c.dense ? ", dense" : "") << (c.periodic ? "" : ", open ends");
}

std::string name_of(const ::testing::TestParamInfo<Case>& info) {
    return fmt::format("N{}_{}{}{}", info.param.n, to_string(info.param.timing),
                       info.param.dense ? "_dense" : "", info.param.periodic ? "" : "_open");
}

Scene group(const Case& c) {
    Scene s = c.dense ? fixture::dense_group(c.n, c.timing) : fixture::table1_group(c.n, c.timing);
    s.effects.periodic_x = c.periodic;
    return s;
}

struct Result {
    std::vector<double> x, y, u, v;
    ContactCounters counters;
    std::vector<Event> events;
    std::uint64_t fused_steps = 0, fused_fallbacks = 0;
    std::vector<Hop> hops;  // the statistics' hops and sequences, from the events
    std::vector<double> sequences;
};

// `steps` steps of the group on `threads` threads, statistics counting after the first 10,
// the storage sorted into x order every `sort_interval` steps (storage_order.hpp; 0:
// never), the contacts fused into the pass in tiles of `tile_places` (0: not fused). The
// states are returned by particle number, whatever slot each ended in.
Result run(const Case& c, int threads, bool force_fallback = false,
           std::uint32_t sort_interval = 16, std::size_t tile_places = 0) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);
    const Scene s = group(c);
    Engine e(s, StreamDomain::particle, std::size_t(c.n), *s.domain.length);
    auto& st = e.state();
    for (std::size_t i = 0; i < std::size_t(c.n); ++i) {
        const double slot = c.dense ? double(i / 2) + 0.5 : double(i) + 0.5;
        const double x = *s.domain.length * slot / (c.dense ? (c.n + 1) / 2 : c.n);
        // Dense: two layers, 1.2 d apart in y, so that the start has no overlap.
        fixture::place(st, i, fixture::saltating_start(5, i, x, c.dense ? 2 : 1, int(i % 2)));
    }
    ContactOptions options;
    options.force_undo = force_fallback;
    options.tile_fusion = tile_places > 0;
    if (tile_places > 0) options.tile_places = tile_places, options.fuse_min = 4 * tile_places;
    e.scheduler().set_options(options);
    e.set_storage_sort_interval(sort_interval);
    std::vector<Event> events;
    for (int k = 0; k < c.steps; ++k) {
        e.step(std::uint64_t(k), k >= 10);
        events.insert(events.end(), e.step_events().begin(), e.step_events().end());
    }
    omp_set_num_threads(saved);
    if (sort_interval > 0) {
        EXPECT_GT(e.storage_sorts(), 0u);
    }
    const auto by_number = [&](const std::vector<double>& a) {
        std::vector<double> out(a.size());
        for (std::size_t k = 0; k < a.size(); ++k) out[std::size_t(st.id(k))] = a[k];
        return out;
    };
    return {by_number(st.x),
            by_number(st.y),
            by_number(st.u),
            by_number(st.v),
            e.contacts().counters(),
            events,
            e.contacts().diagnostics().fused_steps,
            e.contacts().diagnostics().fused_fallbacks,
            e.statistics().hops(),
            e.statistics().hops_per_sequence()};
}

// The first index where two arrays differ in their bits, or -1.
long first_difference(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) return 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (std::memcmp(&a[i], &b[i], sizeof(double)) != 0) return long(i);
    return -1;
}

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// The first event where two logs differ (in any field's bits), or -1.
long first_event_difference(const std::vector<Event>& a, const std::vector<Event>& b) {
    if (a.size() != b.size()) return long(std::min(a.size(), b.size()));
    for (std::size_t k = 0; k < a.size(); ++k) {
        const Event &p = a[k], &q = b[k];
        const bool same = p.kind == q.kind && p.i == q.i && p.j == q.j &&
                          p.elastic_fallback == q.elastic_fallback && same_bits(p.t, q.t) &&
                          same_bits(p.x, q.x) && same_bits(p.y, q.y) &&
                          same_bits(p.alpha, q.alpha) && same_bits(p.u_out, q.u_out) &&
                          same_bits(p.v_out, q.v_out) && same_bits(p.momentum_up, q.momentum_up) &&
                          same_bits(p.energy_change, q.energy_change) &&
                          same_bits(p.momentum_error, q.momentum_error);
        if (!same) return long(k);
    }
    return -1;
}

void expect_same(const Case& c, const Result& one, const Result& two,
                 const char* what = "1 thread vs 2 threads") {
    ASSERT_GT(one.counters.bed_impacts, 0u) << "the test needs contacts to mean anything";
    const std::pair<const char*, const std::vector<double>*> arrays[] = {
        {"x", &one.x}, {"y", &one.y}, {"u", &one.u}, {"v", &one.v}};
    const std::vector<double>* other[] = {&two.x, &two.y, &two.u, &two.v};
    for (std::size_t a = 0; a < 4; ++a) {
        const long i = first_difference(*arrays[a].second, *other[a]);
        EXPECT_EQ(i, -1) << arrays[a].first << " differs after " << c.steps
                         << " steps, first at particle " << i << ": "
                         << (i >= 0 ? fmt::format("{:.17g} vs {:.17g} ({})",
                                                  (*arrays[a].second)[std::size_t(i)],
                                                  (*other[a])[std::size_t(i)], what)
                                    : "");
    }
    const ContactCounters &p = one.counters, &q = two.counters;
    EXPECT_EQ(p.bed_impacts, q.bed_impacts);
    EXPECT_EQ(p.particle_collisions, q.particle_collisions);
    EXPECT_EQ(p.stops, q.stops);
    EXPECT_EQ(p.relaunches, q.relaunches);
    EXPECT_EQ(p.elastic_fallbacks, q.elastic_fallbacks);
    EXPECT_EQ(p.energy_gains, q.energy_gains);
    EXPECT_EQ(p.max_events_in_step, q.max_events_in_step);
    EXPECT_TRUE(same_bits(p.max_overlap, q.max_overlap))
        << p.max_overlap << " vs " << q.max_overlap;
    EXPECT_TRUE(same_bits(p.max_momentum_error, q.max_momentum_error))
        << p.max_momentum_error << " vs " << q.max_momentum_error;
    EXPECT_EQ(first_event_difference(one.events, two.events), -1)
        << one.events.size() << " events vs " << two.events.size() << " (" << what << ")";
    // The statistics' hops and sequences, from the events in their one order.
    ASSERT_GT(one.hops.size(), 0u);
    ASSERT_EQ(one.hops.size(), two.hops.size()) << what;
    for (std::size_t k = 0; k < one.hops.size(); ++k) {
        const Hop &a = one.hops[k], &b = two.hops[k];
        ASSERT_TRUE(same_bits(a.height_d, b.height_d) && same_bits(a.length_d, b.length_d) &&
                    same_bits(a.duration_s, b.duration_s))
            << "hop " << k << " of " << one.hops.size() << " differs (" << what << ")";
    }
    EXPECT_EQ(one.sequences, two.sequences) << what;
}

class Threads : public ::testing::TestWithParam<Case> {};

TEST_P(Threads, TwoThreadsGiveTheOneThreadBits) {
    const Case c = GetParam();
    const Result one = run(c, 1), two = run(c, 2);
    expect_same(c, one, two);
}

// One thread, the contacts fused into the integrator's pass tile by tile (scheduler.hpp),
// in tiles of 1024 places (the engine's are 4096, at N >= 262144): the one lane's bits.
// Every step but the first (which has no excursion to bound the next by) is fused at
// table 1's density; dense, gaps to cut at are rare and most steps are not.
TEST_P(Threads, TilesFusedIntoThePassGiveTheOneLaneBits) {
    const Case c = GetParam();
    const Result one = run(c, 1), fused = run(c, 1, false, 16, 1024);
    expect_same(c, one, fused, "after the pass vs fused into it");
    EXPECT_EQ(one.fused_steps + one.fused_fallbacks, 0u);
    std::printf("fused: %llu of %d steps, %llu more undone\n",
                static_cast<unsigned long long>(fused.fused_steps), c.steps,
                static_cast<unsigned long long>(fused.fused_fallbacks));
    if (!c.dense) {
        EXPECT_EQ(fused.fused_steps + fused.fused_fallbacks, std::uint64_t(c.steps - 1));
        EXPECT_LE(fused.fused_fallbacks, std::uint64_t(c.steps / 10));
    }
}

// On two threads each thread runs the tiles inside its part of the pass in its own lane,
// and the tiles on the seam run after the pass: the one thread's bits.
TEST_P(Threads, TilesFusedOnTwoThreadsGiveTheOneLaneBits) {
    const Case c = GetParam();
    const Result one = run(c, 1), fused = run(c, 2, false, 16, 1024);
    expect_same(c, one, fused, "one lane vs fused on 2 threads");
    std::printf("fused on 2 threads: %llu of %d steps, %llu more undone\n",
                static_cast<unsigned long long>(fused.fused_steps), c.steps,
                static_cast<unsigned long long>(fused.fused_fallbacks));
    if (!c.dense) {
        EXPECT_EQ(fused.fused_steps + fused.fused_fallbacks, std::uint64_t(c.steps - 1));
        EXPECT_LE(fused.fused_fallbacks, std::uint64_t(c.steps / 10));
    }
    const Result forced = run(c, 2, true, 16, 1024);
    expect_same(c, one, forced, "one lane vs fused on 2 threads and undone");
    EXPECT_EQ(forced.fused_steps, 0u);
}

// Fused tiles undone at the end of the pass (as when they did not stay apart) and run
// again after it: the same bits.
TEST_P(Threads, FusedTilesUndoneGiveTheOneLaneBits) {
    const Case c = GetParam();
    const Result one = run(c, 1), forced = run(c, 1, true, 16, 1024);
    expect_same(c, one, forced, "after the pass vs fused and undone");
    EXPECT_EQ(forced.fused_steps, 0u);
    if (!c.dense) {
        EXPECT_EQ(forced.fused_fallbacks, std::uint64_t(c.steps - 1));
    }
}

// Sorting the storage into x order moves particles between slots and changes nothing
// else: the same bits for every particle, by number, as storage never sorted.
TEST_P(Threads, SortedStorageGivesTheUnsortedBits) {
    const Case c = GetParam();
    const Result unsorted = run(c, 1, false, 0), sorted = run(c, 1, false, 16);
    expect_same(c, unsorted, sorted, "storage never sorted vs sorted every 16 steps");
}

// 20000: above the parallel threshold with few chunks. 40003: above the current engine's parallel
// threshold (32768), and neither a multiple of 8 (SIMD lanes) nor even (the thread split). Open
// ends: no periodic image, so the first lane or tile starts at the domain's end.
INSTANTIATE_TEST_SUITE_P(Group, Threads,
                         ::testing::Values(Case{20000, CollisionTiming::paper, 50},
                                           Case{40003, CollisionTiming::paper, 50},
                                           Case{20000, CollisionTiming::ordered, 50},
                                           Case{20000, CollisionTiming::paper, 50, false, false},
                                           Case{20000, CollisionTiming::paper, 100, true},
                                           Case{20000, CollisionTiming::ordered, 100, true}),
                         name_of);

}  // namespace

// Results do not depend on the OpenMP thread count (issue "performance at scale": on 2
// threads, results bitwise-identical to the one-thread run). A group at table 1's density
// (8 particles per 0.2123 m) is stepped on 1 and on 2 threads from the same start; the
// states (x, y, u, v) must agree bit for bit and so must the contact counters.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "engine/rng.hpp"
#include "engine/simulation.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace bedload;

namespace {

constexpr double kD = 0.004;
constexpr double kTable1Density = 8 / 0.2123;  // particles per metre

struct Case {
    int n;
    CollisionTiming timing;
    int steps;
};

void PrintTo(const Case& c, std::ostream* os) {
    *os << "N = " << c.n << ", " << to_string(c.timing) << " timing, " << c.steps << " steps";
}

std::string name_of(const ::testing::TestParamInfo<Case>& info) {
    return fmt::format("N{}_{}", info.param.n, to_string(info.param.timing));
}

Scene group(const Case& c) {
    Scene s;
    s.mode = Mode::group;
    s.flow.tau_star = 0.16;
    s.effects.particle_collisions = s.effects.periodic_x = true;
    s.numerics.collision_timing = c.timing;
    s.domain.length = c.n / kTable1Density;
    s.particles.count = c.n;
    return s;
}

struct Result {
    std::vector<double> x, y, u, v;
    ContactCounters counters;
};

// `steps` steps of the group on `threads` threads, statistics counting after the first 10.
Result run(const Case& c, int threads) {
#ifdef _OPENMP
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);
#else
    (void)threads;
#endif
    const Scene s = group(c);
    Engine e(s, StreamDomain::particle, std::size_t(c.n), *s.domain.length);
    auto& st = e.state();
    for (std::size_t i = 0; i < std::size_t(c.n); ++i) {
        const auto r = [&](std::uint64_t j) { return random_at(5, StreamDomain::placement, i, j); };
        st.x[i] = *s.domain.length * (double(i) + 0.5) / c.n;
        st.y[i] = kD * (0.6 + 5.4 * r(0));
        st.u[i] = 0.5 + 0.6 * r(1);
        st.v[i] = -0.3 + 0.6 * r(2);
    }
    for (int k = 0; k < c.steps; ++k) e.step(std::uint64_t(k), k >= 10);
#ifdef _OPENMP
    omp_set_num_threads(saved);
#endif
    return {st.x, st.y, st.u, st.v, e.contacts().counters()};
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

class Threads : public ::testing::TestWithParam<Case> {};

TEST_P(Threads, TwoThreadsGiveTheOneThreadBits) {
    const Case c = GetParam();
    const Result one = run(c, 1), two = run(c, 2);
    ASSERT_GT(one.counters.bed_impacts, 0u) << "the test needs contacts to mean anything";
    const std::pair<const char*, const std::vector<double>*> arrays[] = {
        {"x", &one.x}, {"y", &one.y}, {"u", &one.u}, {"v", &one.v}};
    const std::vector<double>* other[] = {&two.x, &two.y, &two.u, &two.v};
    for (std::size_t a = 0; a < 4; ++a) {
        const long i = first_difference(*arrays[a].second, *other[a]);
        EXPECT_EQ(i, -1) << arrays[a].first << " differs after " << c.steps
                         << " steps, first at particle " << i << ": "
                         << (i >= 0 ? fmt::format("{:.17g} (1 thread) vs {:.17g} (2 threads)",
                                                  (*arrays[a].second)[std::size_t(i)],
                                                  (*other[a])[std::size_t(i)])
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
}

// 20000: the test size. 40003: above the current engine's parallel threshold
// (32768), and neither a multiple of 8 (SIMD lanes) nor even (the thread split).
INSTANTIATE_TEST_SUITE_P(Group, Threads,
                         ::testing::Values(Case{20000, CollisionTiming::paper, 50},
                                           Case{40003, CollisionTiming::paper, 50},
                                           Case{20000, CollisionTiming::ordered, 50}),
                         name_of);

}  // namespace

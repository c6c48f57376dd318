// Particle-particle collisions (eqs. 5-10), the contact scheduler and periodic x.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "engine/collisions.hpp"
#include "engine/rng.hpp"
#include "engine/simulation.hpp"
#include "tests/scenes.hpp"

using namespace bedload;

namespace {

constexpr double d = 0.004;

using test::free_flight;

void load(Engine& e, const Scene& s) {
    auto& st = e.state();
    for (std::size_t i = 0; i < s.particles.initial.size(); ++i) {
        st.x[i] = s.particles.initial[i].x;
        st.y[i] = s.particles.initial[i].y;
        st.u[i] = s.particles.initial[i].u;
        st.v[i] = s.particles.initial[i].v;
    }
}

double min_distance(const Engine& e) {
    const auto& s = e.state();
    double best = 1e300;
    for (std::size_t i = 0; i < s.size(); ++i)
        for (std::size_t j = i + 1; j < s.size(); ++j) {
            double dx = s.x[i] - s.x[j];
            dx -= e.periodic().image_shift(s.x[i], s.x[j]);
            best = std::min(best, std::hypot(dx, s.y[i] - s.y[j]));
        }
    return best;
}

Vec2 total_momentum(const Engine& e) {
    Vec2 p = Vec2::Zero();
    for (std::size_t i = 0; i < e.state().size(); ++i) p += Vec2(e.state().u[i], e.state().v[i]);
    return p;
}
double kinetic(const Engine& e) {
    double k = 0;
    for (std::size_t i = 0; i < e.state().size(); ++i)
        k += e.state().u[i] * e.state().u[i] + e.state().v[i] * e.state().v[i];
    return 0.5 * k;
}

const CollisionParams kPair{d, 0.9, 0.8, 1e-4};

}  // namespace

TEST(PairCollision, Eq10VectorFormMatchesThePaperMatrix) {
    std::uint64_t draws = 0;
    Stream rng{3, StreamDomain::particle, 0, &draws};
    for (int k = 0; k < 1000; ++k) {
        const double ep = rng.uniform(), fp = rng.uniform();
        const CollisionParams p{d, ep, fp, 0.0};
        const double angle = rng.uniform(0.1, 3.0);  // keeps y1 != y2 for eq. 9
        const Vec2 p1(0, 0), p2 = -d * Vec2(std::cos(angle), std::sin(angle));
        const Vec2 v1(rng.uniform(-1, 1), rng.uniform(-1, 1)),
            v2(rng.uniform(-1, 1), rng.uniform(-1, 1));
        const PairResponse out = collide(p, v1, v2, (p1 - p2).normalized());
        // Eq. 9 and eq. 10 as printed.
        const double phi = std::atan(-(p1.x() - p2.x()) / (p1.y() - p2.y()));
        const double c = std::cos(phi), s = std::sin(phi);
        const double xi1 = (1 + ep) * c * c + (1 - fp) * s * s,
                     xi2 = (1 - ep) * c * c + (1 + fp) * s * s;
        const double xi3 = (1 + ep) * s * s + (1 - fp) * c * c,
                     xi4 = (1 - ep) * s * s + (1 + fp) * c * c;
        const double lam = (ep + fp) * c * s;
        const double u1 = 0.5 * (xi1 * v1.x() + lam * v1.y() + xi2 * v2.x() - lam * v2.y());
        const double w1 = 0.5 * (lam * v1.x() + xi3 * v1.y() - lam * v2.x() + xi4 * v2.y());
        const double u2 = 0.5 * (xi2 * v1.x() - lam * v1.y() + xi1 * v2.x() + lam * v2.y());
        const double w2 = 0.5 * (-lam * v1.x() + xi4 * v1.y() + lam * v2.x() + xi3 * v2.y());
        EXPECT_NEAR(out.v1.x(), u1, 1e-13);
        EXPECT_NEAR(out.v1.y(), w1, 1e-13);
        EXPECT_NEAR(out.v2.x(), u2, 1e-13);
        EXPECT_NEAR(out.v2.y(), w2, 1e-13);
    }
}

class PairGeometry : public ::testing::TestWithParam<double> {};

// Impact parameter b (in d): 0 head-on, 0.5 oblique, 0.999 grazing.
TEST_P(PairGeometry, ConservesMomentumAndLosesTheEnergyEq10Predicts) {
    const double b = GetParam() * d;
    for (auto timing : {CollisionTiming::paper, CollisionTiming::ordered}) {
        // Particle 0 moves right at 0.05 m/s (0.025 d a step, slow enough for eq. 5 to see a
        // grazing overlap) toward particle 1 at rest, offset vertically by b.
        const Scene s =
            free_flight(timing, {{0.05, 0.01, 0.05, 0.0}, {0.05 + 1.2 * d, 0.01 + b, 0.0, 0.0}});
        Engine e(s, StreamDomain::particle, 2, *s.domain.length);
        load(e, s);
        const Vec2 p0 = total_momentum(e);
        const double k0 = kinetic(e);
        int collisions = 0;
        Vec2 n = Vec2::Zero();
        for (std::uint64_t step = 0; step < 80; ++step) {
            e.step(step, true);
            for (const auto& ev : e.step_events())
                if (ev.kind == EventKind::particle_collision) ++collisions;
            if (collisions == 1 && n.isZero()) {
                // The normal at contact: the centre line when the distance is d.
                n = Vec2(-std::sqrt(d * d - b * b), -b).normalized();
            }
        }
        ASSERT_EQ(collisions, 1) << to_string(timing);
        const Vec2 p1 = total_momentum(e);
        EXPECT_LT((p1 - p0).norm() / p0.norm(), 1e-12);
        // Kinetic energy loss of eq. 10: (m/4) [(1 - e_p^2) w_t^2 + (1 - f_p^2) w_n^2] per unit
        // mass.
        const Vec2 w(0.05, 0.0);
        const double wn = w.dot(n), wt2 = w.squaredNorm() - wn * wn;
        const double expected_loss = 0.25 * ((1 - 0.81) * wt2 + (1 - 0.64) * wn * wn);
        EXPECT_NEAR(k0 - kinetic(e), expected_loss, 1e-12);
        EXPECT_LE(kinetic(e), k0);
        if (timing == CollisionTiming::ordered) {
            EXPECT_GT(min_distance(e), d * (1 - 1e-12));
        }
    }
}
INSTANTIATE_TEST_SUITE_P(HeadOnObliqueGrazing, PairGeometry, ::testing::Values(0.0, 0.5, 0.999));

TEST(PairCollision, OrderedTimingCatchesAFastGrazingPassThatEq5Misses) {
    // At 0.5 m/s a step moves 0.25 d, more than the 0.09 d window in which a pair with
    // impact parameter 0.999 d overlaps: the paper's end-of-step test (eq. 5) misses it.
    std::map<CollisionTiming, std::uint64_t> collisions;
    for (auto timing : {CollisionTiming::paper, CollisionTiming::ordered}) {
        const Scene s = free_flight(
            timing, {{0.05, 0.01, 0.5, 0.0}, {0.05 + 1.2 * d, 0.01 + 0.999 * d, 0.0, 0.0}});
        Engine e(s, StreamDomain::particle, 2, *s.domain.length);
        load(e, s);
        for (std::uint64_t step = 0; step < 20; ++step) e.step(step, true);
        collisions[timing] = e.contacts().counters().particle_collisions;
    }
    EXPECT_EQ(collisions[CollisionTiming::paper], 0u);
    EXPECT_EQ(collisions[CollisionTiming::ordered], 1u);
}

TEST(PairCollision, ContactTimeIsWhereTheChordsReachDistanceD) {
    // Head-on at closing speed 1 m/s from a gap of 0.3 d: contact after 0.3 d / 1 m/s.
    const Scene s = free_flight(CollisionTiming::ordered,
                                {{0.05, 0.01, 0.5, 0.0}, {0.05 + 1.3 * d, 0.01, -0.5, 0.0}});
    Engine e(s, StreamDomain::particle, 2, *s.domain.length);
    load(e, s);
    e.step(0, true);
    ASSERT_EQ(e.step_events().size(), 1u);
    EXPECT_NEAR(e.step_events()[0].t, 0.3 * d / 1.0, 1e-15);
    EXPECT_NEAR(e.state().x[1] - e.state().x[0], d + 0.8 * 1.0 * (s.numerics.dt - 0.3 * d), 1e-12);
}

TEST(PairCollision, OverlappingSeparatingPairIsLeftAlone) {
    for (auto timing : {CollisionTiming::paper, CollisionTiming::ordered}) {
        const Scene s =
            free_flight(timing, {{0.05, 0.01, -0.1, 0.0}, {0.05 + 0.5 * d, 0.01, 0.1, 0.0}});
        Engine e(s, StreamDomain::particle, 2, *s.domain.length);
        load(e, s);
        e.step(0, true);
        EXPECT_TRUE(e.step_events().empty());
        EXPECT_EQ(e.state().u[0], -0.1);
        EXPECT_EQ(e.state().u[1], 0.1);
    }
}

TEST(PairCollision, OverlappingApproachingPairCollidesAtTheStepStart) {
    const Scene s = free_flight(CollisionTiming::paper,
                                {{0.05, 0.01, 0.1, 0.0}, {0.05 + 0.9 * d, 0.01, -0.1, 0.0}});
    Engine e(s, StreamDomain::particle, 2, *s.domain.length);
    load(e, s);
    e.step(0, true);
    ASSERT_EQ(e.step_events().size(), 1u);
    EXPECT_EQ(e.step_events()[0].t, 0.0);  // r_c = 0
    EXPECT_NEAR(e.state().u[0], -0.08, 1e-15);
}

TEST(PairCollision, ElasticFallbackBelowTheThresholdIsCounted) {
    const Scene s = free_flight(CollisionTiming::ordered,
                                {{0.05, 0.01, 0.5e-4, 0.0}, {0.05 + d + 1e-8, 0.01, 0.0, 0.0}});
    Engine e(s, StreamDomain::particle, 2, *s.domain.length);
    load(e, s);
    e.step(0, true);
    ASSERT_EQ(e.contacts().counters().elastic_fallbacks, 1u);
    EXPECT_NEAR(e.state().u[1], 0.5e-4, 1e-18);  // f_p = 1 for equal masses: velocities exchange
}

namespace {
void expect_many_body(const Scene& s, int min_collisions) {
    auto run = [&]() {
        Engine e(s, StreamDomain::particle, s.particles.initial.size(), *s.domain.length);
        load(e, s);
        const Vec2 p0 = total_momentum(e);
        double scale = 0;  // sum of |p_i|: the triangle's total momentum is zero
        for (std::size_t i = 0; i < e.state().size(); ++i)
            scale += std::hypot(e.state().u[i], e.state().v[i]);
        const double k0 = kinetic(e);
        std::uint64_t collisions = 0;
        for (std::uint64_t step = 0; step < 10; ++step) {
            e.step(step, true);
            EXPECT_GT(min_distance(e), d * (1 - 1e-12)) << "step " << step;
        }
        collisions = e.contacts().counters().particle_collisions;
        EXPECT_GE(collisions, std::uint64_t(min_collisions));
        EXPECT_LT((total_momentum(e) - p0).norm() / scale, 1e-12);
        EXPECT_LE(kinetic(e), k0 * (1 + 1e-14));
        return e.state().x;
    };
    EXPECT_EQ(run(), run());  // deterministic
}
}  // namespace

TEST(ManyBody, LineOfThreeInContactInOneStep) {
    // A Newton's cradle: particle 0 hits 1, which touches 2; all within one step.
    expect_many_body(free_flight(CollisionTiming::ordered, {{0.05 - 1.1 * d, 0.01, 1.0, 0.0},
                                                            {0.05, 0.01, 0.0, 0.0},
                                                            {0.05 + d, 0.01, 0.0, 0.0}}),
                     2);
}

TEST(ManyBody, TriangleConvergingOnOnePoint) {
    const double r = 0.6 * d, c = 0.05;
    std::vector<InitialState> init;
    for (int k = 0; k < 3; ++k) {
        const double a = 2 * kPi * k / 3 + 0.1;
        init.push_back(
            {c + r * std::cos(a), 0.01 + r * std::sin(a), -1.0 * std::cos(a), -1.0 * std::sin(a)});
    }
    expect_many_body(free_flight(CollisionTiming::ordered, init), 3);
}

TEST(Periodic, CollisionAcrossTheBoundaryEqualsTheSameCollisionInside) {
    const double L = 0.1;
    auto final_state = [&](double x0) {
        const Scene s =
            free_flight(CollisionTiming::ordered,
                        {{x0, 0.01, 0.5, 0.1}, {x0 + 1.2 * d, 0.01 + 0.3 * d, -0.2, 0.0}}, L);
        Engine e(s, StreamDomain::particle, 2, L);
        load(e, s);
        for (auto& x : e.state().x) e.periodic().wrap(x);
        for (std::uint64_t step = 0; step < 10; ++step) e.step(step, true);
        EXPECT_EQ(e.contacts().counters().particle_collisions, 1u);
        return e.state();
    };
    const auto inside = final_state(0.05);
    const auto across = final_state(L - 0.6 * d);  // the pair straddles x = L
    for (int i = 0; i < 2; ++i) {
        EXPECT_NEAR(across.u[i], inside.u[i], 1e-12);
        EXPECT_NEAR(across.v[i], inside.v[i], 1e-12);
        double dx = (across.x[i] - inside.x[i]) - (L - 0.6 * d - 0.05);
        dx -= L * std::nearbyint(dx / L);
        EXPECT_NEAR(dx, 0.0, 1e-12);
        EXPECT_NEAR(across.y[i], inside.y[i], 1e-12);
    }
}

TEST(Periodic, ParticleCrossingUpstreamWrapsToTheFarEnd) {
    const double L = 0.1;
    const Scene s = free_flight(CollisionTiming::ordered, {{0.0005, 0.01, -1.0, 0.0}}, L);
    Engine e(s, StreamDomain::particle, 1, L);
    load(e, s);
    e.step(0, true);
    EXPECT_NEAR(e.state().x[0], L - 0.0015, 1e-15);
    EXPECT_EQ(e.state().wraps[0], -1);
}

namespace {
// A dilute group with the full physics, started from given states.
Scene full_physics_group(int n, double length, CollisionTiming timing) {
    Scene s;
    s.mode = Mode::group;
    s.effects.particle_collisions = s.effects.periodic_x = true;
    s.numerics.collision_timing = timing;
    s.domain.length = length;
    std::uint64_t draws = 0;
    Stream rng{5, StreamDomain::placement, 0, &draws};
    for (int i = 0; i < n; ++i)
        s.particles.initial.push_back({length * (i + 0.25) / n, d * rng.uniform(0.6, 6.0),
                                       rng.uniform(0.3, 1.0), rng.uniform(-0.2, 0.2)});
    s.particles.count = n;
    s.run.t_end = 1.0;
    s.run.spin_up = 0.0;
    s.run.block = 0.5;
    return s;
}
}  // namespace

TEST(Periodic, ShiftingEveryXGivesTheSameRun) {
    // x + offset rounds differently and collisions are chaotic (the difference grows ~10x
    // every 10 steps here), so the stated tolerance is 1e-9 d on positions over a horizon
    // of 0.2 s (100 steps, ~25 collisions), and identical contact counts over 0.5 s.
    const double L = 0.08, offset = 0.0371;
    const Scene a = full_physics_group(12, L, CollisionTiming::ordered);
    Scene b = a;
    for (auto& p : b.particles.initial) p.x = std::fmod(p.x + offset, L);
    Engine ea(a, StreamDomain::particle, 12, L), eb(b, StreamDomain::particle, 12, L);
    load(ea, a);
    load(eb, b);
    for (std::uint64_t step = 0; step < 250; ++step) {
        ea.step(step, true);
        eb.step(step, true);
        if (step + 1 != 100) continue;
        for (int i = 0; i < 12; ++i) {
            double dx = eb.state().x[i] - ea.state().x[i] - offset;
            dx -= L * std::nearbyint(dx / L);
            EXPECT_NEAR(dx, 0.0, 1e-9 * d) << i;
            EXPECT_NEAR(eb.state().y[i], ea.state().y[i], 1e-9 * d) << i;
        }
        EXPECT_GT(ea.contacts().counters().particle_collisions, 10u);
    }
    EXPECT_EQ(ea.contacts().counters().particle_collisions,
              eb.contacts().counters().particle_collisions);
    EXPECT_EQ(ea.contacts().counters().bed_impacts, eb.contacts().counters().bed_impacts);
}

TEST(BroadPhase, SortedSweepGivesTheSameRunAsAllPairs) {
    const Scene s = full_physics_group(40, 0.12, CollisionTiming::ordered);
    Engine sweep(s, StreamDomain::particle, 40, 0.12, false),
        oracle(s, StreamDomain::particle, 40, 0.12, true);
    load(sweep, s);
    load(oracle, s);
    for (std::uint64_t step = 0; step < 300; ++step) {
        sweep.step(step, true);
        oracle.step(step, true);
    }
    EXPECT_GT(sweep.contacts().counters().particle_collisions, 20u);
    EXPECT_EQ(sweep.state().x, oracle.state().x);
    EXPECT_EQ(sweep.state().v, oracle.state().v);
}

TEST(BroadPhase, SweepMeetsChordsGoingUpstream) {
    // The sweep looks ahead of a place by its own chord's end, d, and the farthest any
    // chord goes upstream (not the largest excursion either way), and so does the search
    // after a contact: every other particle here starts against a weak flow, so paths do
    // go upstream, into their neighbours'. Either reach without its upstream term fails.
    for (const CollisionTiming timing : {CollisionTiming::paper, CollisionTiming::ordered}) {
        Scene s = full_physics_group(200, 1.0, timing);
        s.flow.u_star = 0.02;  // a weak flow, slow to turn them round
        for (std::size_t i = 0; i < s.particles.initial.size(); ++i)
            s.particles.initial[i].u = i % 2 ? -1.5 : 1.5;
        Engine sweep(s, StreamDomain::particle, 200, 1.0, false),
            oracle(s, StreamDomain::particle, 200, 1.0, true);
        load(sweep, s);
        load(oracle, s);
        for (std::uint64_t step = 0; step < 100; ++step) {
            sweep.step(step, true);
            oracle.step(step, true);
        }
        EXPECT_GT(sweep.contacts().counters().particle_collisions, 20u);
        EXPECT_EQ(sweep.contacts().counters().particle_collisions,
                  oracle.contacts().counters().particle_collisions);
        EXPECT_EQ(sweep.state().x, oracle.state().x);
        EXPECT_EQ(sweep.state().v, oracle.state().v);
    }
}

TEST(BroadPhase, SweepByOffsetGivesTheSameRunAsAllPairs) {
    // Columns of grains stacked one above another: every place has partners within reach,
    // as many places ahead as its column is high, so the dense chunks' vector passes by
    // offset run, then their rest one partner at a time past the last pass, and the last
    // places of the order meet images past x = L.
    constexpr int columns = 12, per_column = 24;
    for (const CollisionTiming timing : {CollisionTiming::paper, CollisionTiming::ordered}) {
        const double length = columns * 4.0 * d;
        Scene s = full_physics_group(columns * per_column, length, timing);
        std::uint64_t draws = 0;
        Stream rng{7, StreamDomain::placement, 0, &draws};
        for (int c = 0; c < columns; ++c)
            for (int k = 0; k < per_column; ++k) {
                auto& p = s.particles.initial[std::size_t(c * per_column + k)];
                p.x = length * (c + 0.5) / columns + 0.2 * d * rng.uniform(-1.0, 1.0);
                p.y = d * (0.6 + 1.3 * k);
                p.u = rng.uniform(0.3, 1.0);
                p.v = rng.uniform(-0.2, 0.2);
            }
        Engine sweep(s, StreamDomain::particle, columns * per_column, length, false),
            oracle(s, StreamDomain::particle, columns * per_column, length, true);
        load(sweep, s);
        load(oracle, s);
        for (std::uint64_t step = 0; step < 60; ++step) {
            sweep.step(step, true);
            oracle.step(step, true);
        }
        EXPECT_GT(sweep.contacts().diagnostics().chunks_swept_by_offset, 30u);
        EXPECT_GT(sweep.contacts().diagnostics().places_swept_past_offsets, 30u);
        EXPECT_GT(sweep.contacts().counters().particle_collisions, 50u);
        EXPECT_EQ(sweep.contacts().counters().particle_collisions,
                  oracle.contacts().counters().particle_collisions);
        EXPECT_EQ(sweep.contacts().counters().max_overlap,
                  oracle.contacts().counters().max_overlap);
        EXPECT_EQ(sweep.state().x, oracle.state().x);
        EXPECT_EQ(sweep.state().v, oracle.state().v);
    }
}

TEST(Group, CollisionsOffBehavesExactlyAsSingleRunsWithTheSameStreams) {
    Scene group = full_physics_group(6, 0.1, CollisionTiming::paper);
    group.effects.particle_collisions = false;
    Engine g(group, StreamDomain::particle, 6, 0.1);
    load(g, group);
    for (std::uint64_t step = 0; step < 500; ++step) g.step(step, true);
    for (int k = 0; k < 6; ++k) {
        Scene one = group;
        one.particles.initial = {group.particles.initial[std::size_t(k)]};
        one.particles.count = 1;
        Engine e(one, StreamDomain::particle, 1, 0.1);
        load(e, one);
        e.state().contact[0].id = std::uint64_t(k);
        for (std::uint64_t step = 0; step < 500; ++step) e.step(step, true);
        EXPECT_EQ(e.state().x[0], g.state().x[std::size_t(k)]);
        EXPECT_EQ(e.state().y[0], g.state().y[std::size_t(k)]);
        EXPECT_EQ(e.state().u[0], g.state().u[std::size_t(k)]);
        EXPECT_EQ(e.state().v[0], g.state().v[std::size_t(k)]);
    }
    EXPECT_GT(g.contacts().counters().bed_impacts, 20u);
}

TEST(Group, OverlappingInitialPositionsAreAClearError) {
    Scene s = full_physics_group(2, 0.1, CollisionTiming::paper);
    s.particles.initial[1].x = s.particles.initial[0].x + 0.5 * d;
    s.particles.initial[1].y = s.particles.initial[0].y;
    try {
        simulate(s, nullptr);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("overlap"), std::string::npos);
    }
}

TEST(Group, OrderedModeWorkBoundIsAnErrorWithAMessage) {
    // A cradle of six: the impulse runs down the line and the inelastic balls catch up
    // again, more than one contact per particle in the first step.
    std::vector<InitialState> line{{0.05 - 1.1 * d, 0.01, 1.0, 0.0}};
    for (int k = 0; k < 5; ++k) line.push_back({0.05 + k * d, 0.01, 0.0, 0.0});
    Scene s = free_flight(CollisionTiming::ordered, line);
    {
        Engine probe(s, StreamDomain::particle, 6, *s.domain.length);
        load(probe, s);
        probe.step(0, true);
        ASSERT_GT(probe.step_events().size(), 6u);  // the bound below really is exceeded
    }
    s.numerics.max_contacts_per_particle = 1;
    Engine e(s, StreamDomain::particle, 6, *s.domain.length);
    load(e, s);
    try {
        e.step(0, true);
        FAIL() << "no error";
    } catch (const std::runtime_error& err) {
        EXPECT_NE(std::string(err.what()).find("max_contacts_per_particle"), std::string::npos);
    }
}

TEST(Group, DenseBedLoadKeepsEveryParticleWithoutOverlap) {
    // tau* ~ 1: u* = sqrt((s-1) g d), many collisions per step; a short run.
    Scene s;
    s.mode = Mode::group;
    s.effects.particle_collisions = s.effects.periodic_x = true;
    s.numerics.collision_timing = CollisionTiming::ordered;
    s.flow.u_star = std::sqrt(1.6 * 9.81 * d);
    s.flow.tau_star = 1.0;
    s.run.prerun_t_end = 30;
    s.run.t_end = 2.0;
    s.run.spin_up = 0.5;
    s.run.block = 0.5;
    s.domain.initial_length = 0.1;
    const RunOutcome out = simulate(s, nullptr);
    // Much denser than table 1 (8 particles in 0.21 m).
    EXPECT_GT(double(out.n) / *out.length, 4.0 * 8 / 0.21);
    EXPECT_EQ(out.nan_count, 0u);
    EXPECT_GT(out.counters.particle_collisions, 200u);
    EXPECT_LT(out.counters.max_overlap, 1e-9 * d);
    EXPECT_LT(out.counters.max_momentum_error, 1e-12);
    EXPECT_EQ(out.counters.energy_gains, 0u);
}

// The starting states as `run` makes them (start_particles): given states that overlap are
// an input error naming the first pair by number, periodic images included; placed ones
// keep apart.
TEST(StartParticles, OverlappingGivenStatesNameTheFirstPair) {
    const double length = 0.1;
    // 1 and 3 overlap, and so do 2 and 4; 0 and 5 only across the periodic boundary.
    Scene s = free_flight(CollisionTiming::paper,
                          {{0.001, 0.01, 0, 0},
                           {0.030, 0.01, 0, 0},
                           {0.060, 0.02, 0, 0},
                           {0.032, 0.01, 0, 0},
                           {0.062, 0.02, 0, 0},
                           {length - 0.001, 0.01, 0, 0}},
                          length);
    const auto start = [](const Scene& sc) {
        Engine e(sc, StreamDomain::particle, sc.particles.initial.size(), *sc.domain.length);
        start_particles(sc, nullptr, e);
        return e.state().x;
    };
    const auto expect_named = [&](const std::string& pair) {
        try {
            start(s);
            ADD_FAILURE() << "overlapping starts were accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("particles " + pair + " overlap"),
                      std::string::npos)
                << e.what();
        }
    };
    expect_named("0 and 5");
    s.particles.initial[5].x = length / 2 + 0.001;  // now 1 and 3 come first
    expect_named("1 and 3");
    s.effects.particle_collisions = false;  // grains that pass through each other may
    EXPECT_EQ(start(s).size(), 6u);
}

TEST(StartParticles, APlacedGroupKeepsApart) {
    Scene s = free_flight(CollisionTiming::paper, {}, 0.05);
    s.particles.count = 12;  // 0.05 m: 12 grains of 4 mm, a tight fit
    Prerun pre;
    for (int k = 0; k < 50; ++k) pre.samples.push_back({0.0, d * (0.6 + 0.1 * k), 0.5, 0.0});
    const std::vector<InitialState> a = place_group(s, pre, 7), b = place_group(s, pre, 7);
    ASSERT_EQ(a.size(), 12u);
    EXPECT_EQ(a, b);  // the seed decides
    EXPECT_NE(a, place_group(s, pre, 8));
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_GE(a[i].x, 0.0);
        EXPECT_LT(a[i].x, 0.05);
        for (std::size_t j = i + 1; j < a.size(); ++j) {
            double dx = a[i].x - a[j].x;
            dx -= 0.05 * std::nearbyint(dx / 0.05);
            EXPECT_GE(std::hypot(dx, a[i].y - a[j].y), d) << i << ", " << j;
        }
    }
}

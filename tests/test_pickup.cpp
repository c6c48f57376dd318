// particles.count: pickup (docs/pickup.md): the pick-up rate as published, the balance
// N/L = (realised rate) x (sequence duration), the realised rate against the nominal one,
// a run below the threshold, the bound particles.max_count, determinism, and the default
// scenes left as they were.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/physics.hpp"
#include "core/pickup.hpp"
#include "engine/parallel.hpp"
#include "engine/simulation.hpp"
#include "test_util.hpp"
#include "tests/run_steps.hpp"

using namespace bedload;

namespace {

// Table 1's grains with pick-ups over a 0.2 m slab, at friction velocity u*.
Scene pickup_scene(double u_star, double t_end, std::vector<std::string> set = {}) {
    set.insert(set.end(),
               {"particles.count=pickup", "domain.length=0.2", "flow.tau_star=~",
                fmt::format("flow.u_star={}", u_star), fmt::format("run.t_end={}", t_end),
                "run.min_blocks=1000", "output.trajectories=false", "output.events=false"});
    return load_scene_file(test::config("table1_group.yaml"), set);
}

// u* of a Shields number for table 1's grains.
double u_star_of(double tau_star) {
    return std::sqrt(tau_star * 1.6 * kGravity * 0.004);
}

struct PickupResult {
    std::uint64_t ids = 0;
    double mean_n = 0, mean_n_se = 0, realised = 0, nominal = 0, sequence = 0;
    double drawn = 0, dropped = 0, counted_seconds = 0, length = 0;
};

PickupResult run_pickup(const Scene& scene) {
    PickupResult r;
    // The steps of `run` (simulate), on an engine whose pick-up source the test can read.
    std::optional<Prerun> none;
    const Scene eff = resolve_scene(scene, none);
    Engine e(eff, StreamDomain::particle, std::size_t(eff.particles.max_count), *eff.domain.length);
    e.start_pickup(bed_shear_stress(eff));
    PickupSource& p = *e.pickup();
    test::step_as_run(e, eff);
    r.ids = p.ids_issued();
    r.mean_n = p.total().mean_n();
    r.mean_n_se = p.mean_n_stderr();
    r.realised = p.realised_rate_per_length();
    r.nominal = p.rate_per_length();
    r.sequence = p.mean_sequence_duration();
    r.drawn = double(p.total().drawn);
    r.dropped = double(p.total().dropped);
    r.counted_seconds = p.total().duration;
    r.length = *eff.domain.length;
    return r;
}

}  // namespace

TEST(Pickup, RateIsNakagawaTsujimotoAtTheShieldsNumberOfTheBedShearStress) {
    const Scene s = pickup_scene(0.116, 10);
    const PickupModel m(s);
    const double tau = m.shields_number(bed_shear_stress(s));
    EXPECT_NEAR(tau, 0.116 * 0.116 / (1.6 * kGravity * 0.004), 1e-12);  // 0.214, not 0.16
    const double scale = std::sqrt(0.004 / (1.6 * kGravity));
    EXPECT_NEAR(m.rate_per_grain(tau) * scale, 0.03 * tau * std::pow(1 - 0.035 / tau, 3), 1e-15);
    EXPECT_NEAR(m.rate_per_grain(tau), 0.236, 0.001);
    EXPECT_NEAR(m.rate_per_length(tau), m.rate_per_grain(tau) / (kPi / 4 * 0.004), 1e-9);
    EXPECT_EQ(m.rate_per_grain(m.threshold()), 0.0);
    EXPECT_EQ(m.rate_per_grain(0.02), 0.0);
}

// Little's law: the moving grains per metre are the pick-ups per second per metre times the
// time a grain moves, at table 1 and at two other Shields numbers.
TEST(Pickup, BalanceOfNAgainstRealisedRateTimesSequenceDuration) {
    for (const double tau : {0.214, 0.12, 0.4}) {
        const PickupResult r = run_pickup(pickup_scene(u_star_of(tau), 120));
        ASSERT_GT(r.counted_seconds, 40.0) << "tau* = " << tau;
        const double n_per_m = r.mean_n / r.length;
        const double balance = r.realised * r.sequence;
        const double se = r.mean_n_se / r.length;
        EXPECT_LT(std::abs(n_per_m - balance), 3 * se)
            << "tau* = " << tau << ": N/L = " << n_per_m << " per m, rate x duration = " << balance
            << ", SE " << se;
    }
}

// Below crowding the realised rate is the nominal one, within 3 sigma of the Poisson count;
// at table 1, where a sixth is dropped, the drawn count still is.
TEST(Pickup, RealisedRateMatchesNominalBelowCrowding) {
    const PickupResult low = run_pickup(pickup_scene(u_star_of(0.07), 200));
    ASSERT_GT(low.counted_seconds, 100.0);
    EXPECT_LT(low.dropped, 0.01 * low.drawn);
    const double expected = low.nominal * low.length * low.counted_seconds;
    const double added = low.realised * low.length * low.counted_seconds;
    EXPECT_LT(std::abs(added - expected), 3 * std::sqrt(expected))
        << added << " pick-ups added, " << expected << " expected";
    const PickupResult t1 = run_pickup(pickup_scene(0.116, 120));
    const double drawn_expected = t1.nominal * t1.length * t1.counted_seconds;
    EXPECT_LT(std::abs(t1.drawn - drawn_expected), 3 * std::sqrt(drawn_expected));
}

TEST(Pickup, BelowThresholdEndsCompleteWithNoGrainsAndSaysWhy) {
    const RunOutcome o = simulate(pickup_scene(0.04, 50), nullptr);
    EXPECT_TRUE(o.complete);
    EXPECT_FALSE(o.converged);
    EXPECT_EQ(o.n, 0u);
    ASSERT_TRUE(o.mean_n);
    EXPECT_EQ(*o.mean_n, 0.0);
    EXPECT_NE(o.note.find("threshold"), std::string::npos) << o.note;
    EXPECT_EQ(o.note.find('\n'), std::string::npos);
}

TEST(Pickup, PassingMaxCountIsAnErrorNamingTheKey) {
    try {
        simulate(pickup_scene(0.116, 20, {"particles.max_count=5"}), nullptr);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("particles.max_count"), std::string::npos) << e.what();
    }
}

TEST(Pickup, SameRunOnOneAndTwoThreads) {
    const Scene s = pickup_scene(u_star_of(0.4), 8, {"run.spin_up=1", "run.block=1"});
    const int saved = max_threads();
    omp_set_num_threads(1);
    const PickupResult one = run_pickup(s);
    omp_set_num_threads(2);
    const PickupResult two = run_pickup(s);
    omp_set_num_threads(saved);
    EXPECT_EQ(one.ids, two.ids);
    EXPECT_EQ(one.mean_n, two.mean_n);
    EXPECT_EQ(one.sequence, two.sequence);
    EXPECT_EQ(one.dropped, two.dropped);
}

TEST(Pickup, SceneNeedsGroupModeAndANumericLength) {
    const std::string path = test::config("table1_group.yaml");
    const auto error = [&](const std::vector<std::string>& set) {
        try {
            load_scene_file(path, set);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(error({"particles.count=pickup"}).find("domain.length"), std::string::npos);
    EXPECT_NE(error({"particles.count=pickup", "domain.length=0.2", "mode=single",
                     "effects=[drag, gravity, bed_rebound, stopping]"})
                  .find("mode: group"),
              std::string::npos);
    const Scene s = load_scene_file(path, {"particles.count=pickup", "domain.length=0.2"});
    EXPECT_TRUE(s.particles.by_pickup);
    EXPECT_EQ(load_scene_text(emit_scene(s), "emitted"), s);
}

// The keys of the pick-up are not written into a scene that does not use them, so a default
// run's effective scene (and run file) reads as before.
TEST(Pickup, DefaultSceneDoesNotMentionThePickup) {
    const Scene s = load_scene_file(test::config("table1_group.yaml"));
    const std::string yaml = emit_scene(s);
    EXPECT_EQ(yaml.find("pickup:"), std::string::npos);
    EXPECT_EQ(yaml.find("max_count"), std::string::npos);
    EXPECT_EQ(yaml.find("count: pickup"), std::string::npos);
    Scene changed = s;
    changed.pickup.F0 = 0.05;
    EXPECT_EQ(load_scene_text(emit_scene(changed), "emitted"), changed);
}

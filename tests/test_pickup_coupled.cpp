// particles.count: pickup with the effect fluid_coupling (docs/fluid-coupling.md, "With the
// pick-up rate"): the pick-up feels the column's bed shear tau_f(0), not rho u*^2, in its
// rate and its velocity; the draws follow the rate it feels; the run is the same on one and
// two threads; and a run without the coupling keeps its fixed rate.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/physics.hpp"
#include "core/pickup.hpp"
#include "engine/fluid_coupling.hpp"
#include "engine/parallel.hpp"
#include "engine/simulation.hpp"
#include "test_util.hpp"
#include "tests/run_steps.hpp"

using namespace bedload;

namespace {

// Table 1's grains with pick-ups over a 0.2 m slab at the Shields number tau* of rho u*^2.
Scene coupled_pickup_scene(double tau_star, bool coupled, double t_end = 12) {
    const double u_star = std::sqrt(tau_star * 1.6 * kGravity * 0.004);
    Scene s = load_scene_file(
        test::config("table1_group.yaml"),
        {"particles.count=pickup", "domain.length=0.2", "flow.tau_star=~",
         fmt::format("flow.u_star={}", u_star), fmt::format("run.t_end={}", t_end), "run.spin_up=2",
         "run.block=1", "run.min_blocks=1000", "output.trajectories=false", "output.events=false"});
    s.effects.fluid_coupling = coupled;
    return s;
}

struct CoupledPickup {
    double tau_star = 0, shields_of_bed_shear = 0, pickup_u = 0, expected_u = 0;
    double clear_water_tau_star = 0, clear_water_rate = 0, mean_rate = 0, mean_tau_star = 0;
    double drawn = 0, added = 0, counted_seconds = 0, mean_n = 0, sequence = 0;
    std::uint64_t ids = 0, dropped = 0;
    bool varies = false;
};

// The steps of `run` (simulate) on an engine the test can read.
CoupledPickup run(const Scene& scene) {
    std::optional<Prerun> none;
    const Scene eff = resolve_scene(scene, none);
    Engine e(eff, StreamDomain::particle, std::size_t(eff.particles.max_count), *eff.domain.length);
    e.start_pickup(bed_shear_stress(eff));
    PickupSource& p = *e.pickup();
    CoupledPickup r;
    r.clear_water_tau_star = p.tau_star();
    r.clear_water_rate = p.rate_per_length();
    test::step_as_run(e, eff);
    r.tau_star = p.tau_star();
    r.pickup_u = p.pickup_u();
    if (const FluidCoupling* f = e.fluid()) {
        const double tau_b = f->fluid_shear_at_bed();
        r.shields_of_bed_shear = p.model().shields_number(tau_b);
        r.expected_u = eff.particles.pickup_u_ustar * std::sqrt(tau_b / eff.fluid.density);
    }
    r.mean_rate = p.mean_rate_per_length();
    r.mean_tau_star = p.mean_tau_star();
    r.drawn = double(p.total().drawn);
    r.added = double(p.total().added);
    r.counted_seconds = p.total().duration;
    r.mean_n = p.total().mean_n();
    r.sequence = p.mean_sequence_duration();
    r.ids = p.ids_issued();
    r.dropped = p.total().dropped;
    r.varies = p.shear_varies();
    return r;
}

}  // namespace

// The pick-up's tau* and velocity are those of the column's last tau_f(0), bit for bit, and
// lower than the clear-water ones: the grains have taken shear from the flow at the bed.
TEST(PickupCoupled, FeelsTheColumnsShearAtTheBed) {
    const CoupledPickup r = run(coupled_pickup_scene(0.4, true));
    ASSERT_TRUE(r.varies);
    ASSERT_GT(r.ids, 20u);
    EXPECT_EQ(r.tau_star, r.shields_of_bed_shear);
    EXPECT_EQ(r.pickup_u, r.expected_u);
    EXPECT_LT(r.tau_star, r.clear_water_tau_star);
    EXPECT_LT(r.mean_tau_star, r.clear_water_tau_star);
    EXPECT_LT(r.mean_rate, r.clear_water_rate);
}

// The pick-ups drawn follow the rate the column sets: the count drawn over the counted time
// against the time integral of the nominal rate, within 3 sigma of a Poisson count, and far
// below the clear-water count.
TEST(PickupCoupled, DrawsFollowTheRateItFeels) {
    const CoupledPickup r = run(coupled_pickup_scene(0.2, true, 40));
    const double length = 0.2;
    const double expected = r.mean_rate * length * r.counted_seconds;
    ASSERT_GT(expected, 100.0);
    EXPECT_NEAR(r.drawn, expected, 3.0 * std::sqrt(expected));
    const double clear_water = r.clear_water_rate * length * r.counted_seconds;
    EXPECT_GT(clear_water - r.drawn, 3.0 * std::sqrt(clear_water));
}

TEST(PickupCoupled, SameRunOnOneAndTwoThreads) {
    const Scene s = coupled_pickup_scene(0.4, true);
    const int saved = max_threads();
    omp_set_num_threads(1);
    const CoupledPickup one = run(s);
    omp_set_num_threads(2);
    const CoupledPickup two = run(s);
    omp_set_num_threads(saved);
    EXPECT_EQ(one.ids, two.ids);
    EXPECT_EQ(one.mean_n, two.mean_n);
    EXPECT_EQ(one.sequence, two.sequence);
    EXPECT_EQ(one.tau_star, two.tau_star);
    EXPECT_EQ(one.mean_rate, two.mean_rate);
}

// Without the coupling the bed shear is rho u*^2 throughout: the fixed rate, as before.
TEST(PickupCoupled, UncoupledKeepsTheFixedRate) {
    const CoupledPickup r = run(coupled_pickup_scene(0.4, false));
    EXPECT_FALSE(r.varies);
    EXPECT_EQ(r.tau_star, r.clear_water_tau_star);
    EXPECT_EQ(r.mean_rate, r.clear_water_rate);
}

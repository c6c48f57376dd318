// The example scenes of configs/ (README.md): each runs with `bedload run`, and each
// shows the physics it is there for.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/simulation.hpp"
#include "test_util.hpp"

using namespace bedload;
using bedload::test::cli;
using bedload::test::config;
using bedload::test::describe;
using bedload::test::TempDir;

TEST(Examples, EachRunsWithBedloadRun) {
    TempDir dir;
    for (const std::string name : {"ballistic_still_water", "pair_collision", "dense_bed_load"}) {
        std::vector<std::string> args{"run", config(name + ".yaml"), "-o", dir / (name + ".h5")};
        if (name == "dense_bed_load")  // a short run; the full one takes a few seconds
            for (const char* s :
                 {"run.t_end=1.0", "run.spin_up=0.2", "run.block=0.4", "run.prerun_t_end=20"})
                args.insert(args.end(), {"--set", s});
        const auto r = cli(args);
        EXPECT_EQ(r.exit_code, 0) << name << "\n" << describe(r);
        EXPECT_TRUE(std::filesystem::exists(dir / (name + ".h5"))) << name;
    }
}

TEST(Examples, BallisticFlightFollowsTheParabolaOfReducedGravity) {
    const Scene s = load_scene_file(config("ballistic_still_water.yaml"));
    Engine e(s, StreamDomain::particle, 1, 0.0);
    const InitialState p0 = s.particles.initial.at(0);
    e.state().x[0] = p0.x, e.state().y[0] = p0.y, e.state().u[0] = p0.u, e.state().v[0] = p0.v;
    const double g = (s.sediment.specific_gravity - 1) * 9.81 / s.sediment.specific_gravity;
    const auto steps = std::uint64_t(std::llround(s.run.t_end / s.numerics.dt));
    for (std::uint64_t k = 0; k < steps; ++k) {
        e.step(k, true);
        const double t = double(k + 1) * s.numerics.dt;
        ASSERT_NEAR(e.state().x[0], p0.x + p0.u * t, 1e-14);
        ASSERT_NEAR(e.state().y[0], p0.y + p0.v * t - 0.5 * g * t * t, 1e-14);
        ASSERT_NEAR(e.state().v[0], p0.v - g * t, 1e-13);
    }
    EXPECT_TRUE(e.step_events().empty());
    EXPECT_GT(e.state().y[0], 0.5 * s.sediment.diameter) << "stays above the bed";
}

TEST(Examples, PairCollisionKeepsMomentumAndLosesTheEnergyOfEq10) {
    const Scene s = load_scene_file(config("pair_collision.yaml"));
    Engine e(s, StreamDomain::particle, 2, *s.domain.length);
    auto& st = e.state();
    for (std::size_t i = 0; i < 2; ++i) {
        st.x[i] = s.particles.initial[i].x, st.y[i] = s.particles.initial[i].y;
        st.u[i] = s.particles.initial[i].u, st.v[i] = s.particles.initial[i].v;
    }
    const double px = st.u[0] + st.u[1], py = st.v[0] + st.v[1];
    const double k0 = 0.5 * (st.u[0] * st.u[0] + st.u[1] * st.u[1]);
    Vec2 normal = Vec2::Zero();
    const auto steps = std::uint64_t(std::llround(s.run.t_end / s.numerics.dt));
    for (std::uint64_t k = 0; k < steps; ++k) {
        e.step(k, true);
        for (const auto& ev : e.step_events())
            if (ev.kind == EventKind::particle_collision) {
                // The centres at contact are d apart along the normal; recover it from b.
                const double b = s.particles.initial[1].y - s.particles.initial[0].y;
                const double d = s.sediment.diameter;
                normal = Vec2(-std::sqrt(d * d - b * b), -b).normalized();
            }
    }
    ASSERT_EQ(e.contacts().counters().particle_collisions, 1u);
    EXPECT_NEAR(st.u[0] + st.u[1], px, 1e-15);
    EXPECT_NEAR(st.v[0] + st.v[1], py, 1e-15);
    const Vec2 w(s.particles.initial[0].u - s.particles.initial[1].u, 0.0);
    const double wn = w.dot(normal), wt2 = w.squaredNorm() - wn * wn;
    const double ep = s.particles.e_p, fp = s.particles.f_p;
    const double loss = 0.25 * ((1 - ep * ep) * wt2 + (1 - fp * fp) * wn * wn);
    const double k1 =
        0.5 * (st.u[0] * st.u[0] + st.u[1] * st.u[1] + st.v[0] * st.v[0] + st.v[1] * st.v[1]);
    EXPECT_NEAR(k0 - k1, loss, 1e-15);
}

TEST(Examples, DenseBedLoadIsDenseAndLeavesNoOverlap) {
    Scene s = load_scene_file(
        config("dense_bed_load.yaml"),
        {"run.t_end=1.0", "run.spin_up=0.2", "run.block=0.4", "run.prerun_t_end=20"});
    EXPECT_NEAR(derive(s).tau_star_from_u_star, 1.0, 0.01);
    const RunOutcome out = simulate(s, nullptr);
    EXPECT_GT(double(out.n) / *out.length, 5.0 * 8 / 0.21) << "N = " << out.n;
    EXPECT_GT(out.counters.particle_collisions, 100u);
    EXPECT_LT(out.counters.max_overlap, 1e-9 * s.sediment.diameter);
    EXPECT_EQ(out.nan_count, 0u);
    EXPECT_EQ(out.counters.energy_gains, 0u);
}

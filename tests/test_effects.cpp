// Only the effects a scene calls for (`effects:`, docs/scene.md): an effect switched off changes
// nothing, the extensions switched on change the result, and the templated kernels
// compute what a hand-written kernel without the missing effects computes.
#include <gtest/gtest.h>

#include "bench/handwritten_kernels.hpp"
#include "engine/forces.hpp"
#include "engine/integrator.hpp"
#include "engine/simulation.hpp"

using namespace bedload;

namespace {

// The table-1 single particle for `steps` steps; returns its final (x, y, u, v).
std::array<double, 4> single_run(const Scene& s, std::uint64_t steps) {
    Engine e(s, StreamDomain::particle, 1, 0.0);
    e.state().resting[0] = 1;
    e.state().y[0] = 0.5 * s.sediment.diameter;
    for (std::uint64_t k = 0; k < steps; ++k) e.step(k, true);
    EXPECT_GT(e.contacts().counters().bed_impacts, 10u);
    return {e.state().x[0], e.state().y[0], e.state().u[0], e.state().v[0]};
}

Scene table1() {
    Scene s;
    s.effects = Effects{};
    return s;
}

}  // namespace

TEST(Effects, LiftOffEqualsLiftWithCoefficientZeroAndLiftOnChangesTheRun) {
    const Scene off = table1();
    Scene zero = off, on = off;
    zero.effects.lift = on.effects.lift = true;
    zero.lift.coefficient = 0.0;
    on.lift.coefficient = 0.2;
    const auto a = single_run(off, 3000), b = single_run(zero, 3000), c = single_run(on, 3000);
    // Equal to rounding, not bitwise: GCC contracts a * b + c into FMAs (-ffp-contract=fast,
    // its C++ default) differently in each kernel instantiation.
    for (int q = 0; q < 4; ++q) EXPECT_NEAR(a[q], b[q], 1e-12 * (1 + std::abs(a[q]))) << q;
    EXPECT_GT(std::abs(a[0] - c[0]), 10 * off.sediment.diameter) << "lift must change the run";
}

TEST(Effects, TurbulenceOffEqualsZeroIntensityAndTurbulenceOnChangesTheRun) {
    // The fixed sequence of rebound angles draws nothing from the particle's random stream,
    // so the fluctuations are the only random draws.
    Scene off = table1();
    off.bed.model = BedModel::sequence;
    off.bed.alpha_sequence_deg = {12, 20, 8, 16};
    Scene zero = off, on = off;
    zero.effects.turbulence = on.effects.turbulence = true;
    zero.turbulence.intensity_u = zero.turbulence.intensity_v = 0.0;
    const auto a = single_run(off, 3000), b = single_run(zero, 3000), c = single_run(on, 3000);
    for (int q = 0; q < 4; ++q) EXPECT_NEAR(a[q], b[q], 1e-12 * (1 + std::abs(a[q]))) << q;
    EXPECT_GT(std::abs(a[0] - c[0]), 10 * off.sediment.diameter);
}

TEST(Effects, TurbulenceDrawsFromItsOwnStreamAndLeavesTheBedPhases) {
    // The geometric bed draws each patch's phase from the particle's stream. Turbulence
    // has its own (StreamDomain::turbulence, its own counter), so at zero intensity the
    // bed contacts, and the bed stream's position, are those of a run without it.
    struct Run {
        std::vector<Event> impacts;
        std::uint64_t draws, turbulence_draws;
    };
    auto run = [](const Scene& s) {
        Engine e(s, StreamDomain::particle, 1, 0.0);
        e.state().resting[0] = 1;
        e.state().y[0] = 0.5 * s.sediment.diameter;
        Run out;
        for (std::uint64_t k = 0; k < 3000; ++k) {
            e.step(k, true);
            for (const Event& ev : e.step_events())
                if (ev.kind == EventKind::bed_impact) out.impacts.push_back(ev);
        }
        out.draws = e.state().contact[0].draws;
        out.turbulence_draws =
            e.state().turbulence_draws.empty() ? 0 : e.state().turbulence_draws[0];
        return out;
    };
    const Scene off = table1();
    ASSERT_EQ(off.bed.model, BedModel::geometric);
    Scene zero = off;
    zero.effects.turbulence = true;
    zero.turbulence.intensity_u = zero.turbulence.intensity_v = 0.0;
    const Run a = run(off), b = run(zero);
    ASSERT_GT(a.impacts.size(), 10u);
    EXPECT_GT(a.draws, 10u);
    EXPECT_EQ(a.draws, b.draws);
    EXPECT_EQ(a.turbulence_draws, 0u);
    EXPECT_EQ(b.turbulence_draws, 2u * 3000u);  // two normals a step from two uniforms
    ASSERT_EQ(a.impacts.size(), b.impacts.size());
    const double d = off.sediment.diameter;
    for (std::size_t k = 0; k < a.impacts.size(); ++k) {
        EXPECT_NEAR(a.impacts[k].x, b.impacts[k].x, 1e-9 * d) << k;
        EXPECT_NEAR(a.impacts[k].alpha, b.impacts[k].alpha, 1e-9) << k;
    }
    // The pre-run's particle and a group's particle 0 share an id but not a stream.
    EXPECT_NE(turbulence_domain(StreamDomain::prerun), turbulence_domain(StreamDomain::particle));
}

TEST(Effects, AddedMassOffEqualsCoefficientZero) {
    Scene off = table1(), zero = table1();
    off.effects.added_mass = false;
    zero.sediment.added_mass_coefficient = 0.0;
    EXPECT_EQ(single_run(off, 2000), single_run(zero, 2000));
}

namespace {
template <class Hand>
void expect_same_result(bool drag, bool gravity) {
    Scene s = table1();
    s.effects.drag = drag;
    s.effects.gravity = gravity;
    const Physics p(s);
    const Dynamics dyn = select_dynamics(s);
    ParticleArrays a;
    a.resize(64);
    std::uint64_t draws = 0;
    Stream rng{2, StreamDomain::placement, 0, &draws};
    for (std::size_t i = 0; i < 64; ++i) {
        a.x[i] = rng.uniform(0, 0.2);
        a.y[i] = rng.uniform(0.002, 0.03);
        a.u[i] = rng.uniform(0, 1.2);
        a.v[i] = rng.uniform(-0.4, 0.4);
    }
    a.resting[5] = 1;
    ParticleArrays b = a;
    dyn.advance(p, dyn.rk45, a, s.numerics.dt);
    handwritten::advance_rk4(Hand{p}, b, s.numerics.dt);
    // To a few ulp, not bitwise: the two loops are vectorised separately, so the compiler
    // may contract a different set of a * b + c into FMAs, or take its scalar copy.
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_NEAR(a.x_end[i], b.x_end[i], 1e-15 * std::abs(b.x_end[i]) + 1e-300);
        EXPECT_NEAR(a.y_end[i], b.y_end[i], 1e-15 * std::abs(b.y_end[i]) + 1e-300);
        EXPECT_NEAR(a.u_end[i], b.u_end[i], 1e-14 * std::abs(b.u_end[i]) + 1e-300);
        EXPECT_NEAR(a.v_end[i], b.v_end[i], 1e-14 * std::abs(b.v_end[i]) + 1e-300);
    }
}
}  // namespace

TEST(Effects, TemplatedKernelsEqualHandWrittenKernelsWithoutTheMissingEffects) {
    expect_same_result<handwritten::DragGravity>(true, true);
    expect_same_result<handwritten::DragOnly>(true, false);
    expect_same_result<handwritten::GravityOnly>(false, true);
}

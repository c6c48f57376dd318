// The single-particle physics: drag, settling, integrators, bed rebound, stop.
#include <gtest/gtest.h>

#include <cmath>

#include "core/physics.hpp"
#include "engine/bed_rebound.hpp"
#include "engine/forces.hpp"
#include "engine/integrator.hpp"
#include "engine/simulation.hpp"

using namespace bedload;

namespace {
Scene table1() {
    Scene s;
    s.effects = Effects{};
    return s;
}
}  // namespace

TEST(Drag, FiniteAtZeroRelativeVelocity) {
    Scene s = table1();
    s.flow.u_star = 0.0;
    const Physics p(s);
    const Acceleration<true, false, false, false> accel{p};
    double ax = 1, ay = 1;
    accel(0.01, 0.0, 0.0, 0.0, 0.0, ax, ay);
    EXPECT_EQ(ax, 0.0);
    EXPECT_EQ(ay, 0.0);
    // Re -> 0: the coefficient tends to the Stokes value 18 nu / ((s + C_M) d^2), not infinity.
    EXPECT_TRUE(std::isfinite(p.drag_linear));
    EXPECT_NEAR(p.drag_linear, 18.0 * s.fluid.viscosity / ((2.6 + 0.5) * 0.004 * 0.004), 1e-12);
}

TEST(Drag, SettlingSpeedMatchesRootOfDragBalance) {
    Scene s = table1();
    s.flow.u_star = 0.0;
    const Physics p(s);
    const Derived d = derive(s);
    // The root satisfies k(w) w = (s-1) g / (s + C_M).
    const double k = p.drag_quadratic * d.settling_speed + p.drag_linear;
    EXPECT_NEAR(k * d.settling_speed, p.reduced_gravity, 1e-12 * p.reduced_gravity);
    // Integrate a fall in still water for 50 relaxation times.
    const Acceleration<true, true, false, false> accel{p};
    double x = 0, y = 0, u = 0, v = 0;
    const double dt = d.relaxation_time / 50;
    for (int n = 0; n < 2500; ++n)
        integrate_one<IntegratorKind::rk4>(accel, 0.0, 0.0, dt, x, y, u, v);
    EXPECT_NEAR(-v, d.settling_speed, 1e-6 * d.settling_speed);
}

TEST(Integrator, Rk4IsFourthOrderOnTheDragOde) {
    Scene s = table1();
    const Physics p(s);
    const Acceleration<true, true, false, false> accel{p};
    auto end_state = [&](IntegratorKind kind, int steps) {
        double x = 0, y = 0.01, u = 0.0, v = 0.3;
        const double dt = 0.05 / steps;
        for (int n = 0; n < steps; ++n) {
            if (kind == IntegratorKind::rk4)
                integrate_one<IntegratorKind::rk4>(accel, 0.0, 0.0, dt, x, y, u, v);
            if (kind == IntegratorKind::heun)
                integrate_one<IntegratorKind::heun>(accel, 0.0, 0.0, dt, x, y, u, v);
            if (kind == IntegratorKind::euler)
                integrate_one<IntegratorKind::euler>(accel, 0.0, 0.0, dt, x, y, u, v);
        }
        return std::array<double, 4>{x, y, u, v};
    };
    const auto ref = end_state(IntegratorKind::rk4, 4096);
    auto error = [&](IntegratorKind kind, int steps) {
        const auto e = end_state(kind, steps);
        return std::abs(e[2] - ref[2]) + std::abs(e[3] - ref[3]);
    };
    const double order_rk4 =
        std::log2(error(IntegratorKind::rk4, 16) / error(IntegratorKind::rk4, 32));
    const double order_heun =
        std::log2(error(IntegratorKind::heun, 64) / error(IntegratorKind::heun, 128));
    const double order_euler =
        std::log2(error(IntegratorKind::euler, 64) / error(IntegratorKind::euler, 128));
    EXPECT_NEAR(order_rk4, 4.0, 0.3);
    EXPECT_NEAR(order_heun, 2.0, 0.2);
    EXPECT_NEAR(order_euler, 1.0, 0.15);
}

TEST(BedRebound, Eq4MatchesMatrixFormForRandomAngles) {
    std::uint64_t draws = 0;
    Stream rng{7, StreamDomain::particle, 0, &draws};
    for (int k = 0; k < 1000; ++k) {
        const double a = rng.uniform(-1.5, 1.5), e = rng.uniform(), f = rng.uniform();
        const Vec2 v(rng.uniform(-1, 1), rng.uniform(-1, 1));
        const double c = std::cos(a), s = std::sin(a);
        Eigen::Matrix2d m;
        m << e * c * c - f * s * s, (e + f) * c * s, (e + f) * c * s, e * s * s - f * c * c;
        const Vec2 expected = m * v;
        const Vec2 got = rebound_velocity(v, a, e, f);
        EXPECT_NEAR(got.x(), expected.x(), 1e-14);
        EXPECT_NEAR(got.y(), expected.y(), 1e-14);
    }
}

TEST(BedRebound, VirtualAngleSignConvention) {
    // Hitting the upstream face of a grain: the normal points upstream (n_x < 0), alpha > 0.
    const Vec2 n = Vec2(-0.5, std::sqrt(0.75));
    EXPECT_GT(virtual_rebound_angle(n), 0.0);
    EXPECT_NEAR(virtual_rebound_angle(n), std::asin(0.5), 1e-15);
}

namespace {
// Distribution of alpha for a straight approach at angle theta below horizontal.
std::vector<double> alphas(double theta_deg, int n) {
    Scene s = table1();
    const BedParams bed(s, 0.05);
    std::vector<double> out;
    const double d = s.sediment.diameter, th = theta_deg * kPi / 180.0;
    std::uint64_t draws = 0;
    Stream rng{11, StreamDomain::particle, 0, &draws};
    for (int k = 0; k < n; ++k) {
        const Vec2 start(0.0, 0.5 * d);
        const Vec2 vel(std::cos(th), -std::sin(th));
        const double dt = 2.0 * d;  // long enough to reach the grains
        Segment seg = Segment::straight(start, vel, 0.0, dt);
        const BedPatch patch{start.x() - rng.uniform() * bed.spacing, 0, std::uint64_t(k)};
        const BedContact hit = find_bed_contact(bed, seg, 0.0, &patch, rng, 0);
        if (hit.r >= 0) out.push_back(hit.virtual_rebound_angle);
    }
    return out;
}
}  // namespace

TEST(BedRebound, GeometricAlphaSymmetricForVerticalIncidence) {
    const auto a = alphas(90.0, 20000);
    ASSERT_EQ(a.size(), 20000u);
    double mean = 0, positive = 0;
    for (double x : a) mean += x, positive += x > 0;
    mean /= double(a.size());
    EXPECT_NEAR(mean, 0.0, 0.01);
    EXPECT_NEAR(positive / double(a.size()), 0.5, 0.02);
}

TEST(BedRebound, GeometricAlphaSkewedToUpstreamFacesForShallowIncidence) {
    const auto a = alphas(10.0, 20000);
    ASSERT_EQ(a.size(), 20000u);
    double mean = 0, positive = 0;
    for (double x : a) mean += x, positive += x > 0;
    mean /= double(a.size());
    EXPECT_GT(mean, 0.2);                          // radians
    EXPECT_GT(positive / double(a.size()), 0.85);  // mostly upstream faces
}

TEST(Stop, ThresholdIsTheSpeedThatClimbsTheProtrusion) {
    Scene s = table1();
    const Derived d = derive(s);
    const double g_eff = (2.6 - 1.0) * 9.81 / (2.6 + 0.5);
    EXPECT_NEAR(d.stop_speed, std::sqrt(2.0 * g_eff * 0.1 * 0.004), 1e-15);
    EXPECT_TRUE(saltation_stops(Vec2(1.0, 0.999 * d.stop_speed), d.stop_speed));
    EXPECT_FALSE(saltation_stops(Vec2(1.0, 1.001 * d.stop_speed), d.stop_speed));
    EXPECT_TRUE(saltation_stops(Vec2(1.0, -0.01), d.stop_speed));  // downward always stops
}

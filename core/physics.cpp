#include "core/physics.hpp"

namespace bedload {

Physics::Physics(const Scene& sc) {
    d = sc.sediment.diameter;
    s = sc.sediment.specific_gravity;
    rho = sc.fluid.density;
    nu = sc.fluid.viscosity;
    added_mass = sc.effects.added_mass ? sc.sediment.added_mass_coefficient : 0.0;
    cd_inf = sc.sediment.drag_coefficient_inf;
    flow = LogLawFlow{sc.flow.u_star, sc.flow.kappa, sc.flow.log_origin_d * d,
                      sc.flow.roughness_d * d};
    const double inertia = s + added_mass;
    drag_quadratic = sc.effects.drag ? 3.0 * cd_inf / (4.0 * inertia * d) : 0.0;
    drag_linear = sc.effects.drag ? 3.0 * 24.0 * nu / (4.0 * inertia * d * d) : 0.0;
    reduced_gravity = sc.effects.gravity ? (s - 1.0) * kGravity / inertia : 0.0;
    lift_factor = sc.effects.lift ? 3.0 * sc.lift.coefficient / (4.0 * inertia * d) : 0.0;
    contact_level = 0.5 * d;
    mass = s * rho * kShape3 * d * d * d;
}

double mpm_rate(double tau_star, double s, double d) {
    if (tau_star <= 0.047) return 0.0;
    return 8.0 * std::pow(tau_star - 0.047, 1.5) * std::sqrt((s - 1.0) * kGravity * d * d * d);
}

Derived derive(const Scene& sc) {
    const double d = sc.sediment.diameter, s = sc.sediment.specific_gravity;
    const double nu = sc.fluid.viscosity, cd = sc.sediment.drag_coefficient_inf;
    const double cm = sc.effects.added_mass ? sc.sediment.added_mass_coefficient : 0.0;
    Derived out{};
    out.tau_star_from_u_star = sc.flow.u_star * sc.flow.u_star / ((s - 1.0) * kGravity * d);
    out.tau_star = sc.flow.tau_star.value_or(out.tau_star_from_u_star);
    // k(w) w = g' with k = 3 (cd w + 24 nu/d) / (4 (s+C_M) d): (s + C_M) cancels, so
    // cd w^2 + (24 nu/d) w - (4/3) (s-1) g d = 0.
    const double b = 24.0 * nu / d, c = 4.0 / 3.0 * (s - 1.0) * kGravity * d;
    out.settling_speed = cd > 0 ? (-b + std::sqrt(b * b + 4.0 * cd * c)) / (2.0 * cd) : c / b;
    out.relaxation_time = 4.0 * (s + cm) * d / (3.0 * (2.0 * cd * out.settling_speed + b));
    out.stokes_relaxation_time = (s + cm) * d * d / (18.0 * nu);
    out.stop_speed =
        std::sqrt(2.0 * kGravity * (s - 1.0) / (s + cm) * sc.bed.stop_protrusion_d * d);
    out.mpm_rate = mpm_rate(out.tau_star, s, d);
    if (sc.flow.depth && sc.flow.slope)
        out.u_star_from_depth_slope = std::sqrt(kGravity * *sc.flow.depth * *sc.flow.slope);
    if (sc.flow.depth) {
        // Depth average of our own flow model, by the midpoint rule on 4000 cells.
        const Physics p(sc);
        const int n = 4000;
        const double h = *sc.flow.depth;
        double sum = 0;
        for (int i = 0; i < n; ++i) sum += p.flow.velocity((i + 0.5) * h / n);
        out.mean_velocity_from_log_law = sum / n;
    }
    return out;
}

}  // namespace bedload

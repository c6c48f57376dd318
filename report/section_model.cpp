#include <fmt/format.h>

#include <cmath>

#include "core/physics.hpp"
#include "report/sections.hpp"

namespace bedload::report {

namespace {

std::string value_of(double v, const char* unit = "") {
    return fmt::format("{:g}{}", v, unit);
}

// One row of the table of values the runs used: what it is, its symbol, how to read it from a
// scene, where it comes from, and whether it is an assumption (a value the paper leaves open).
struct SceneValue {
    const char* quantity;
    const char* symbol;
    std::string (*value)(const Scene&);
    const char* source;
    bool assumption;
};

const SceneValue kSceneValues[] = {
    {"grain diameter", "<i>d</i>",
     [](const Scene& s) { return value_of(s.sediment.diameter, " m"); }, "table 1 (glass beads)",
     false},
    {"specific gravity", "<i>s</i> = σ/ρ",
     [](const Scene& s) { return value_of(s.sediment.specific_gravity); }, "table 1", false},
    {"water density", "ρ", [](const Scene& s) { return value_of(s.fluid.density, " kg/m³"); },
     "water; not in the paper", false},
    {"kinematic viscosity", "ν",
     [](const Scene& s) { return value_of(s.fluid.viscosity, " m²/s"); }, "not in the paper", true},
    {"friction velocity (drives the flow)", "<i>u</i><sub>*</sub>",
     [](const Scene& s) { return value_of(s.flow.u_star, " m/s"); }, "table 1", false},
    {"Shields number (drives the MPM count)", "τ<sub>*</sub>",
     [](const Scene& s) {
         return s.flow.tau_star ? value_of(*s.flow.tau_star) : std::string("from u*");
     },
     "table 1", false},
    {"depth, slope, mean velocity (informational)",
     "<i>h</i>, <i>I</i><sub>e</sub>, <i>U</i><sub>m</sub>",
     [](const Scene& s) {
         return fmt::format("{}, {}, {}", s.flow.depth ? value_of(*s.flow.depth, " m") : "—",
                            s.flow.slope ? value_of(*s.flow.slope) : "—",
                            s.flow.mean_velocity ? value_of(*s.flow.mean_velocity, " m/s") : "—");
     },
     "table 1", false},
    {"von Kármán constant", "κ", [](const Scene& s) { return value_of(s.flow.kappa); },
     "the rough-wall log law", false},
    {"roughness height", "<i>k</i><sub>s</sub>/<i>d</i>",
     [](const Scene& s) { return value_of(s.flow.roughness_d); }, "the rough-wall log law", true},
    {"log-law origin below the crests", "<i>y</i><sub>0</sub>/<i>d</i>",
     [](const Scene& s) { return value_of(s.flow.log_origin_d); },
     "the rough-wall log law (published 0.15–0.3 d)", true},
    {"drag coefficient, Re → ∞", "<i>C</i><sub>D∞</sub>",
     [](const Scene& s) { return value_of(s.sediment.drag_coefficient_inf); }, "paper, eq. 3",
     false},
    {"added-mass coefficient", "<i>C</i><sub>M</sub>",
     [](const Scene& s) { return value_of(s.sediment.added_mass_coefficient); }, "paper", false},
    {"integrator", "", [](const Scene& s) { return to_string(s.numerics.integrator); },
     "paper: “Runge–Kutta”; classical RK4", true},
    {"time step", "Δ<i>t</i>", [](const Scene& s) { return value_of(s.numerics.dt, " s"); },
     "paper", false},
    {"contact timing", "", [](const Scene& s) { return to_string(s.numerics.collision_timing); },
     "paper's method = paper", false},
    {"bed rebound model", "α",
     [](const Scene& s) {
         return s.bed.model == BedModel::geometric
                    ? fmt::format("geometric, λ = {:g}, jitter {:g} d", s.bed.spacing_d,
                                  s.bed.jitter_d)
                    : fmt::format("uniform, |α| ≤ {:g}°", s.bed.alpha_max_deg);
     },
     "the paper does not print α's distribution", true},
    {"bed restitution, tangential", "<i>e</i>", [](const Scene& s) { return value_of(s.bed.e); },
     "not in the paper", true},
    {"bed restitution, normal", "<i>f</i>", [](const Scene& s) { return value_of(s.bed.f); },
     "not in the paper", true},
    {"stop threshold protrusion", "",
     [](const Scene& s) { return value_of(s.bed.stop_protrusion_d, " d"); },
     "paper; effective gravity (s−1)/(s+C<sub>M</sub>) in v<sub>stop</sub>", true},
    {"particle restitution, tangential", "<i>e</i><sub>p</sub>",
     [](const Scene& s) { return value_of(s.particles.e_p); }, "not in the paper", true},
    {"particle restitution, normal", "<i>f</i><sub>p</sub>",
     [](const Scene& s) { return value_of(s.particles.f_p); }, "not in the paper", true},
    {"elastic below normal approach speed", "",
     [](const Scene& s) { return value_of(s.particles.elastic_below, " m/s"); },
     "inelastic-collapse remedy", true},
    {"pick-up: centre height, velocity", "",
     [](const Scene& s) {
         return fmt::format("y = {:g} d, (u, v) = ({:g}, {:g}) u*", s.particles.pickup_y_d,
                            s.particles.pickup_u_ustar, s.particles.pickup_v_ustar);
     },
     "not in the paper", true},
    {"particle count, domain length", "<i>N</i>, <i>L</i>",
     [](const Scene& s) {
         return fmt::format("{}, {}",
                            s.particles.count ? std::to_string(*s.particles.count) : "auto",
                            s.domain.length ? fmt::format("{:.5f} m", *s.domain.length) : "auto");
     },
     "MPM and the pre-run mean velocity ū<sub>pre</sub> (our reading)", true},
    {"effects", "",
     [](const Scene& s) {
         std::string e;
         for (const auto& n : s.effects.names()) e += (e.empty() ? "" : ", ") + n;
         return e;
     },
     "the run's effect set (docs/scene.md)", false},
    {"seed, statistics bins", "",
     [](const Scene& s) { return fmt::format("{}, {:g} d", s.run.seed, s.stats.bin_width_d); }, "",
     false},
};

// Every value the runs used, from their effective scenes, with its source.
void values_table(const ReportContext& c, Page& page) {
    const std::string assumption = " <span class=\"assumption\">assumption</span>";
    std::vector<std::vector<std::string>> rows;
    for (const SceneValue& v : kSceneValues)
        rows.push_back({v.quantity, v.symbol, c.single.scene ? v.value(*c.single.scene) : "—",
                        c.group.scene ? v.value(*c.group.scene) : "—",
                        std::string(v.source) + (v.assumption ? assumption : "")});
    page.table(
        {"quantity", "symbol", "single run", "group run", "source"}, rows,
        "Every value the runs used, from their effective scenes. Stopped particles in the "
        "group run are "
        "relaunched from the bed at the same x with the pick-up velocity, so N stays constant "
        "(an assumption).");
}

// " differs by X %" when a stated value is more than 5 % off the derived one.
std::string mismatch(double stated, double derived) {
    return std::fabs(stated - derived) > 0.05 * std::fabs(derived)
               ? fmt::format(" <span class=\"assumption\">differs by {:.0f} %</span>",
                             100.0 * (stated - derived) / derived)
               : std::string();
}

// Quantities derived from a scene, and where table 1 disagrees with them.
void derived_table(const Scene& sc, Page& page) {
    const Derived dv = derive(sc);
    std::vector<std::vector<std::string>> rows;
    rows.push_back({"settling speed", "<i>w</i><sub>s</sub>",
                    fmt::format("{:.4f} m/s", dv.settling_speed), ""});
    rows.push_back({"drag relaxation time at w<sub>s</sub>", "τ<sub>p</sub>",
                    fmt::format("{:.4g} s (Δt/τ<sub>p</sub> = {:.3f})", dv.relaxation_time,
                                sc.numerics.dt / dv.relaxation_time),
                    ""});
    rows.push_back(
        {"stop speed", "<i>v</i><sub>stop</sub>", fmt::format("{:.4f} m/s", dv.stop_speed), ""});
    rows.push_back({"Shields number from u*", "<i>u</i><sub>*</sub>²/((s−1)gd)",
                    fmt::format("{:.3f}", dv.tau_star_from_u_star),
                    sc.flow.tau_star
                        ? fmt::format("table: {:g}{}", *sc.flow.tau_star,
                                      mismatch(*sc.flow.tau_star, dv.tau_star_from_u_star))
                        : ""});
    if (dv.u_star_from_depth_slope)
        rows.push_back({"friction velocity from depth and slope", "√(g h I<sub>e</sub>)",
                        fmt::format("{:.4f} m/s", *dv.u_star_from_depth_slope),
                        fmt::format("table: {:g} m/s{}", sc.flow.u_star,
                                    mismatch(sc.flow.u_star, *dv.u_star_from_depth_slope))});
    if (dv.mean_velocity_from_log_law)
        rows.push_back(
            {"depth-averaged log law", "<i>U</i><sub>m</sub>",
             fmt::format("{:.3f} m/s", *dv.mean_velocity_from_log_law),
             sc.flow.mean_velocity
                 ? fmt::format("table: {:g} m/s{}", *sc.flow.mean_velocity,
                               mismatch(*sc.flow.mean_velocity, *dv.mean_velocity_from_log_law))
                 : ""});
    rows.push_back({"Meyer-Peter &amp; Müller rate", "<i>q</i><sub>B</sub>",
                    num(dv.mpm_rate, 5) + " m²/s",
                    fmt::format("at τ<sub>*</sub> = {:g}", dv.tau_star)});
    page.table({"derived quantity", "symbol", "value", "note"}, rows,
               "Quantities derived from the group scene. Table 1 of the paper is not "
               "self-consistent: "
               "the flow follows u* = 11.6 cm/s, the particle count τ* = 0.16.");
}

}  // namespace

void model_section(const ReportContext& c, Page& page) {
    page.section("model", "The model in brief");
    page.para(
        "Uniform spheres of diameter <i>d</i> saltate in a vertical plane one grain thick over a "
        "fixed, "
        "irregular bed, driven by the mean flow of a rough-wall log law (clear-water "
        "approximation: the "
        "particles do not change the flow). Each particle obeys eqs. 1–3 of the paper: drag with "
        "<i>C</i><sub>D</sub> = <i>C</i><sub>D∞</sub> + 24/Re, added mass and buoyant weight, "
        "integrated "
        "with Runge–Kutta at the paper's Δ<i>t</i>. A bed contact maps the velocity through a "
        "virtual "
        "rebound plane of inclination α (eq. 4: <i>e</i> on the tangential, <i>f</i> on the normal "
        "component); the saltation stops when the outgoing vertical speed cannot climb a 0.1 "
        "<i>d</i> "
        "protrusion. In the group run, particles collide as disks (eqs. 5–10: contact point by "
        "linear "
        "interpolation, tangential part of the relative velocity times <i>e</i><sub>p</sub>, "
        "normal part "
        "times −<i>f</i><sub>p</sub>, applied only to approaching pairs), x is periodic, and the "
        "particle "
        "count follows the paper's flow chart: a single-particle pre-run, then <i>N</i> from the "
        "Meyer-Peter &amp; Müller rate, with <i>L</i> adjusted so that <i>N</i> is an integer.");
    page.para(
        "The paper leaves several values open. Each is a config value, marked "
        "<span class=\"assumption\">assumption</span> below; the sensitivity panel "
        "(<a href=\"#sensitivity\">§ sensitivity</a>) shows what varying it changes.");
    values_table(c, page);
    const Scene* scene = c.group.scene    ? &*c.group.scene
                         : c.single.scene ? &*c.single.scene
                                          : nullptr;
    if (scene) derived_table(*scene, page);
}

}  // namespace bedload::report

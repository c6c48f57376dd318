#include <fmt/format.h>

#include <cmath>

#include "core/physics.hpp"
#include "report/sections.hpp"

namespace bedload::report {

namespace {

// Where the group's collisions happen and how much vertical momentum they pass upward, in
// numbers and in a figure.
void collisions_by_height(const ReportContext& c, const RunData& group, Page& page) {
    double flux = 0, rate = 0;
    for (double m : group.momentum_flux) flux += std::isfinite(m) ? m : 0;
    for (double r : group.collision_rate) rate += std::isfinite(r) ? r : 0;
    const Scene& sc = *group.scene;
    const double weight = group.run("N") * (sc.sediment.specific_gravity - 1.0) * sc.fluid.density *
                          kGravity * kShape3 * std::pow(sc.sediment.diameter, 3) / group.run("L_m");
    // Height below which half of the collisions happen.
    double half = kNaN, acc = 0;
    for (std::size_t i = 0; i < group.collision_rate.size(); ++i) {
        acc += group.collision_rate[i];
        if (acc >= 0.5 * rate) {
            half = group.stats.y[i];
            break;
        }
    }
    const std::string mech = page.next_figure();
    page.para(fmt::format(
        "The paper's explanation of its figs. 6–8: a particle rising from the bed and one "
        "falling from above "
        "meet in the middle of the layer and exchange vertical momentum, so one is sent higher "
        "than a single "
        "particle ever goes while the other falls back early. {} shows where collisions happen "
        "in the group "
        "run and how much vertical momentum they pass upward. Over the run there were {:.0f} "
        "collisions "
        "({:.3g} per second, {:.3g} s<sup>−1</sup> per metre of bed), half of them with the "
        "contact below "
        "y/d = {:.2f}. Collisions pass {:.3g} mN/m of vertical momentum upward, {:.1f} % of "
        "the immersed "
        "weight of the moving grains ({:.3g} mN/m per metre of bed). Bed impacts: {:.0f}; "
        "stops and "
        "relaunches: {:.0f}; inelastic-collapse fallbacks: {:.0f}.",
        mech, group.count("particle_collisions"), group.stat("collisions_per_second"), rate, half,
        flux * 1e3, 100.0 * flux / weight, weight * 1e3, group.count("bed_impacts"),
        group.count("relaunches"), group.count("elastic_fallbacks")));
    page.figure("fig-mechanism", c.svg("mechanism_collisions"),
                "Collisions in the group run by the height of the contact point: (a) frequency per "
                "second and "
                "metre of bed; (b) vertical momentum passed upward per second and metre of bed." +
                    figure_files("mechanism_collisions"));
}

}  // namespace

void mechanism_section(const ReportContext& c, Page& page) {
    page.section("mechanism", "The mechanism: collisions pass momentum upward");
    if (c.usable_group)
        collisions_by_height(c, *c.usable_group, page);
    else
        page.html(fmt::format("<p class=\"bad\">Not shown: the group run is {}.</p>\n",
                              esc(c.group.problem())));
}

}  // namespace bedload::report

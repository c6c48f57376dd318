#include <fmt/format.h>

#include <cmath>

#include "core/physics.hpp"
#include "report/sections.hpp"

namespace bedload::report {

namespace {

// The group's transport rate against Meyer-Peter & Müller: a consistency check, since N is
// set from that rate.
std::vector<std::string> transport_row(const RunData& group) {
    const double q = group.stat("transport_rate_m2_s"), qb = group.run("mpm_rate_m2_s");
    const Estimate qe = block_mean(group.block_transport);
    const double upre = RunData::get(group.prerun_attr, "mean_u_m_s");
    return {"transport rate <i>q</i> (group) <b>— a consistency check</b>",
            fmt::format("Meyer-Peter &amp; Müller (1948): <i>q</i><sub>B</sub> = "
                        "8(τ<sub>*</sub> − 0.047)<sup>3/2</sup>"
                        "√((s−1)gd³), τ<sub>*</sub> = {:g}",
                        group.run("tau_star")),
            plus_minus(q, qe.se) + " m²/s",
            num(qb, 5) + " m²/s",
            fixed(q / qb, 4),
            fmt::format("N is set from MPM and the pre-run velocity, so q/q<sub>B</sub> = "
                        "ū<sub>group</sub>/ū<sub>pre</sub> = {:.4f}/{:.4f} = {:.4f}: the "
                        "ratio only shows "
                        "how collisions change the mean velocity.",
                        group.stat("mean_u_m_s"), upre, group.stat("mean_u_m_s") / upre)};
}

}  // namespace

void comparisons_section(const ReportContext& c, Page& page) {
    const RunData* usable_single = c.usable_single;
    const RunData* usable_group = c.usable_group;
    page.section("comparisons", "Published comparisons");
    std::vector<std::vector<std::string>> rows;
    const RunData* ref = usable_group ? usable_group : usable_single;
    if (ref && ref->scene) {
        const Scene& sc = *ref->scene;
        const double s = sc.sediment.specific_gravity, d = sc.sediment.diameter;
        const double usc = critical_u_star(0.05, s, d);
        if (usable_group) rows.push_back(transport_row(*usable_group));
        auto flvb_row = [&](const RunData& r, double ustar, const std::string& which) {
            const double up = fernandez_luque_van_beek(ustar, usc);
            const double u = r.stat("mean_u_m_s");
            rows.push_back({fmt::format("mean particle velocity ū ({})", which),
                            fmt::format("Fernandez Luque &amp; van Beek (1976): "
                                        "<i>u</i><sub>p</sub> = 11.5(<i>u</i><sub>*</sub> − "
                                        "0.7<i>u</i><sub>*c</sub>), τ<sub>*c</sub> = 0.05, "
                                        "u<sub>*c</sub> = {:.4f} m/s, "
                                        "u<sub>*</sub> = {:.4f} m/s",
                                        usc, ustar),
                            plus_minus(u, r.stat("mean_u_stderr_m_s")) + " m/s",
                            fmt::format("{:.4f} m/s", up), fixed(u / up, 3), ""});
        };
        if (usable_single)
            flvb_row(*usable_single, usable_single->scene->flow.u_star, "single particle");
        if (usable_group) flvb_row(*usable_group, usable_group->scene->flow.u_star, "group");
        const Derived dv = derive(sc);
        if (usable_group && dv.u_star_from_depth_slope) {
            const double up = fernandez_luque_van_beek(*dv.u_star_from_depth_slope, usc);
            rows.push_back(
                {"mean particle velocity ū (group), with u* = √(ghI<sub>e</sub>)",
                 fmt::format("the same formula with the table's other friction velocity, "
                             "u<sub>*</sub> = "
                             "{:.4f} m/s",
                             *dv.u_star_from_depth_slope),
                 plus_minus(usable_group->stat("mean_u_m_s"),
                            usable_group->stat("mean_u_stderr_m_s")) +
                     " m/s",
                 fmt::format("{:.4f} m/s", up), fixed(usable_group->stat("mean_u_m_s") / up, 3),
                 "table 1 is not self-consistent; the run's flow uses u* = "
                 "11.6 cm/s"});
        }
    }
    page.table({"quantity", "published formula", "this run", "published", "ratio", "note"}, rows,
               "Measured quantities against published formulas (cited in § references).");
    page.figure("fig-comparisons", c.svg("published_comparisons"),
                "(a) The group run's transport rate on the Meyer-Peter &amp; Müller curve (by "
                "construction, "
                "since N follows from it). (b) Mean particle velocities against the Fernandez "
                "Luque &amp; van "
                "Beek relation (the two points sit at the same u*, drawn ±0.004 m/s apart to "
                "be told apart). Error bars: ±1 "
                "block standard error." +
                    c.unusable_note() + figure_files("published_comparisons"));
}

}  // namespace bedload::report

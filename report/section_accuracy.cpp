#include <fmt/format.h>

#include "report/sections.hpp"

namespace bedload::report {

void accuracy_section(const ReportContext& c, Page& page) {
    const auto& study = c.study;
    page.section("accuracy", "Accuracy against cost");
    if (study) {
        page.figure(
            "fig-pareto", c.svg("accuracy_vs_cost"),
            fmt::format(
                "Error against wall time per simulated second for each integrator, time step and "
                "contact timing of the study in <code>{}</code>; grey: the Pareto front; open "
                "circle: "
                "the paper's setting (RK4, Δt = 0.002 s, straight-line contacts).{}",
                esc(study->dir.string()), figure_files("accuracy_vs_cost")));
        std::vector<std::vector<std::string>> rows;
        for (const auto& r : study->rows) {
            std::string m;
            for (const auto& name : study->metrics) {
                auto it = r.metrics.find(name);
                if (it != r.metrics.end())
                    m += fmt::format("{}: {:.3g}<br>", esc(name), it->second);
            }
            rows.push_back({esc(r.integrator), fmt::format("{:g}", r.dt), esc(r.contact_timing),
                            fmt::format("{:.4g}", r.wall_s_per_sim_s),
                            m + (r.paper() ? "<b>the paper's setting</b>" : "")});
        }
        page.table({"integrator", "Δt [s]", "contact timing", "wall s / simulated s", "errors"},
                   rows, "The accuracy study's points (accuracy.json).",
                   {false, true, false, true, false});
    } else {
        page.html(
            "<p class=\"absent\">Not given (<code>--study DIR</code> with accuracy.json and "
            "accuracy.csv, "
            "written by <code>bedload study accuracy</code>): no accuracy-against-cost "
            "figure.</p>\n");
    }
}

}  // namespace bedload::report

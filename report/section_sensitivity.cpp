#include <fmt/format.h>

#include "report/sections.hpp"

namespace bedload::report {

namespace {

// A sweep run's key numbers, and how many of the paper's findings it reproduces against its
// own pre-run.
std::vector<std::string> sweep_row(const RunData& r, const std::string& key,
                                   const std::string& value) {
    if (!r.usable())
        return {key, value, "<b>left out</b>", "—", "—", "—", "—", "—", "—", esc(r.problem())};
    const double us = r.scene ? r.scene->flow.u_star : kNaN;
    FindingInputs in;
    in.group = &r.stats;
    in.single = r.prerun ? &*r.prerun : nullptr;
    in.single_problem = "the run has no pre-run";
    in.group_max_hop = describe(r.hop_height).max;
    const auto fs = evaluate_findings(in);
    int rep = 0;
    for (const auto& f : fs) rep += f.verdict == Verdict::reproduced;
    std::string which;
    for (std::size_t k = 0; k < fs.size(); ++k)
        if (fs[k].verdict == Verdict::reproduced)
            which += cat(which.empty() ? "" : ", ", std::to_string(k + 1));
    const double w = r.stats.bin_width();
    double near = 0, mid = 0;
    for (std::size_t i = 0; i < r.stats.bins(); ++i) {
        if (r.stats.y[i] < kNearBedTop)
            near += r.stats.pdf[i] * w;
        else if (r.stats.y[i] < kMiddleTop)
            mid += r.stats.pdf[i] * w;
    }
    return {key,
            value,
            fmt::format("{:.0f}", r.run("N")),
            plus_minus(r.stat("mean_u_m_s") / us, r.stat("mean_u_stderr_m_s") / us),
            fixed(r.stat("mean_hop_height_over_d"), 2),
            fixed(r.stat("mean_hop_length_over_d"), 1),
            fixed(r.stat("transport_rate_m2_s") / r.run("mpm_rate_m2_s"), 3),
            fixed(near, 3),
            fixed(mid, 3),
            fmt::format("{} of {}{}", rep, fs.size(), which.empty() ? "" : " (" + which + ")")};
}

}  // namespace

void sensitivity_section(const ReportContext& c, Page& page) {
    const auto& sweep = c.sweep;
    page.section("sensitivity", "Sensitivity to the assumed values");
    if (sweep) {
        page.para(
            fmt::format("Each assumed value was varied on its own ({} runs from <code>{}</code>); "
                        "each run is the group case "
                        "with its own single-particle pre-run. The panels show how figs. 7 and 8 "
                        "move; the table gives the "
                        "key numbers, and how many of the paper's findings each variant reproduces "
                        "against its own pre-run "
                        "(the pre-run has no block statistics, so its errors come from the bins). "
                        "Baseline: {}.",
                        sweep->entries.size(), esc(sweep->dir.string()),
                        sweep->baseline ? fmt::format("<code>{}</code>", esc(sweep->baseline->path))
                                        : std::string("the group run of this report")));
        page.figure("fig-sens-pdf", c.svg("sensitivity_existence_pdf"),
                    "Existence probability density of the group run for each varied assumption "
                    "(black: baseline)." +
                        figure_files("sensitivity_existence_pdf"));
        page.figure("fig-sens-u", c.svg("sensitivity_velocity"),
                    "Mean particle velocity u/u* of the group run for each varied assumption "
                    "(black: baseline), drawn where p ≥ 0.005." +
                        figure_files("sensitivity_velocity"));
        std::vector<std::vector<std::string>> rows;
        std::vector<std::string> cls;
        auto add = [&](const RunData& r, const std::string& key, const std::string& value) {
            rows.push_back(sweep_row(r, key, value));
            cls.push_back(r.usable() ? "" : "bad");
        };
        if (c.sweep_baseline) add(*c.sweep_baseline, "baseline", "—");
        for (const auto& k : sweep->keys)
            for (const auto& e : sweep->entries)
                if (e.key == k) add(e.run, sweep_label(k), fmt::format("{:g}", e.value));
        page.table({"assumption", "value", "N", "ū/u*", "hop h/d", "hop l/d", "q/q<sub>B</sub>",
                    "P(y/d&lt;2)", "P(2≤y/d&lt;5)", "findings reproduced"},
                   rows,
                   "The group run under each varied assumption. Findings are numbered as in § "
                   "findings, each "
                   "tested against the variant's own pre-run.",
                   {false, true, true, true, true, true, true, true, true, false}, cls);
    } else {
        page.html(
            "<p class=\"absent\">Not given (<code>--sweep DIR</code>): this report has no "
            "sensitivity panel. "
            "<code>make nightly</code> runs the sweeps over e, f, e<sub>p</sub>, f<sub>p</sub>, "
            "the pick-up "
            "velocity and the log-law origin into <code>out/sweep/</code>.</p>\n");
    }
}

}  // namespace bedload::report

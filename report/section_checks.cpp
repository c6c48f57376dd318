#include <fmt/format.h>

#include "report/sections.hpp"

namespace bedload::report {

void checks_section(const ReportContext& c, Page& page) {
    const ReportResult& result = c.result;
    const auto& checks = c.checks;
    page.section("checks", "Checks");
    page.para(
        fmt::format("Each check states its tolerance. {} of {} pass{}.",
                    result.checks - result.checks_failed, result.checks,
                    result.checks_failed
                        ? fmt::format("; <span class=\"fail\">{} fail</span>", result.checks_failed)
                        : ""));
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> cls;
    for (const auto& row : checks) {
        rows.push_back({esc(row.source), esc(row.name), esc(row.check), esc(row.value),
                        esc(row.tolerance), pass_html(row.pass), esc(row.note)});
        cls.push_back(row.pass ? "" : "bad");
    }
    page.table({"source", "case", "check", "value", "tolerance", "result", "note"}, rows,
               "Conservation, overlap, NaN, convergence and determinism from the run files; "
               "the sweep runs; "
               "and the hard-case suite when given.",
               {}, cls);
    page.figure("fig-convergence", c.svg("convergence_blocks"),
                "The statistics block by block: (a) each block's mean particle velocity, (b) the "
                "group's transport "
                "rate per block over the MPM rate. The convergence check compares successive "
                "cumulative blocks." +
                    c.unusable_note() + figure_files("convergence_blocks"));
    if (!c.hard_cases)
        page.html(
            "<p class=\"absent\">No hard-case results given (<code>--checks JSON</code>): the hard "
            "cases are not in this table.</p>\n");
}

}  // namespace bedload::report

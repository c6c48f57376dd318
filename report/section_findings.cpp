#include <fmt/format.h>

#include "report/sections.hpp"

namespace bedload::report {

namespace {

// The verdict of a finding as a coloured word.
std::string verdict_html(Verdict v) {
    switch (v) {
        case Verdict::reproduced:
            return "<span class=\"yes\">Reproduced</span>";
        case Verdict::not_reproduced:
            return "<span class=\"no\">Not reproduced</span>";
        case Verdict::untestable:
            return "<span class=\"na\">Not tested</span>";
    }
    return "";
}

}  // namespace

void findings_section(const ReportContext& c, Page& page) {
    const ReportResult& result = c.result;
    const auto& findings = c.findings;
    page.section("findings", "The paper's findings, tested");
    page.para(fmt::format(
        "The paper reports what collisions change in its figs. 7–8. Each is tested here "
        "with a number defined "
        "in advance, from the two runs: a difference counts when it exceeds {:g} "
        "standard errors, the error "
        "coming from the spread between the statistics blocks of each run (which keeps "
        "the correlation between "
        "height bins). Whether the runs reproduce a finding is a result, not a target: "
        "nothing was tuned. "
        "<b>{} of {} findings are reproduced.</b>",
        kSigmas, result.findings_reproduced, result.findings));
    {
        std::vector<std::vector<std::string>> rows;
        int k = 0;
        for (const auto& f : findings) {
            ++k;
            rows.push_back({fmt::format("{}", k), esc(f.claim), esc(f.test),
                            fmt::format("single: {}<br>group: {}",
                                        esc(f.single_text.empty() ? "—" : f.single_text),
                                        esc(f.group_text.empty() ? "—" : f.group_text)),
                            verdict_html(f.verdict) + "<br>" + esc(f.reason)});
        }
        page.table({"#", "the paper", "test", "values", "verdict"}, rows,
                   "The paper's findings against the runs. Probabilities are fractions "
                   "of the time spent in a layer; velocities are in u*.");
    }
}

}  // namespace bedload::report

#include <fmt/format.h>

#include <cmath>

#include "report/bench_targets.hpp"
#include "report/sections.hpp"

namespace bedload::report {

namespace {

// The benchmark's machine as one line: CPU, cores, build and time step, as far as given.
std::string bench_machine(const Bench& bench) {
    auto context = [&](const char* key) {
        auto it = bench.context.find(key);
        return it == bench.context.end() ? std::string() : it->second;
    };
    std::string machine = context("cpu_model");
    if (!context("cores").empty())
        machine += cat(machine.empty() ? "" : ", ", context("cores")) + " cores";
    else if (bench.cpus > 0)
        machine += fmt::format("{}{} CPUs", machine.empty() ? "" : ", ", bench.cpus);
    if (!context("bedload_arch").empty()) machine += cat(", build ", context("bedload_arch"));
    if (!context("dt_s").empty()) machine += cat(", Δt = ", context("dt_s")) + " s";
    return machine;
}

void cost_figure(const ReportContext& c, const Bench& bench, Page& page) {
    const std::string machine = bench_machine(bench);
    page.figure(
        "fig-cost", c.svg("cost_vs_n"),
        fmt::format("Wall time per particle-step against N, from Google Benchmark ({}{}{}). "
                    "One line per family measured at two or more N; the dashed line is the "
                    "bare RK4 kernel (no contacts) measured in the same run.{}",
                    esc(bench.file.string()), bench.date.empty() ? "" : cat(", ", esc(bench.date)),
                    machine.empty() ? "" : cat("; ", esc(machine)), figure_files("cost_vs_n")));
}

// The performance targets, each a ratio to a baseline measured in the same run.
void targets_table(const Bench& bench, Page& page) {
    std::vector<std::vector<std::string>> rows;
    for (const BenchTarget& t : bench_targets(bench))
        rows.push_back(
            {t.quantity, t.measured, t.target,
             t.pass ? pass_html(*t.pass)
                    : std::string(t.measured == "not measured"
                                      ? "<span class=\"absent\">not measured</span>"
                                      : "—"),
             t.compared + (t.compared.empty() || t.note.empty() ? "" : "<br>") + t.note});
    page.table({"quantity", "measured", "target", "verdict", "from"}, rows,
               "The performance targets as measured ratios: each is quoted against a "
               "baseline measured in the same run (the machine is noisy), except the "
               "LAMMPS anchor, which is quoted, not measured.",
               {false, true, false, false, false});
}

void skipped_table(const Bench& bench, Page& page) {
    if (bench.skipped.empty()) return;
    std::vector<std::vector<std::string>> rows;
    for (const auto& [name, message] : bench.skipped)
        rows.push_back({cat("<code>", esc(name)) + "</code>", esc(message)});
    page.table({"benchmark", "why it has no result"}, rows,
               "Benchmarks of the run that were skipped.");
}

// Every benchmark, with its ratio to a baseline family measured in the same run (the bare
// kernel when present).
void benchmarks_table(const Bench& bench, Page& page) {
    std::vector<std::vector<std::string>> rows;
    std::string base_family;
    for (const auto& r : bench.rows)
        if (r.family.find("bare") != std::string::npos) {
            base_family = r.family;
            break;
        }
    for (const auto& r : bench.rows) {
        // Ratios/ rows time several things per iteration: their figures are counters.
        const bool ratios_row = r.base.rfind("Ratios/", 0) == 0;
        double ratio = kNaN;
        if (!base_family.empty() && !ratios_row)
            for (const auto& b : bench.rows)
                if (b.family == base_family && b.n == r.n)
                    ratio = r.ns_per_item() / b.ns_per_item();
        rows.push_back({cat("<code>", esc(r.name)) + "</code>", r.n > 0 ? std::to_string(r.n) : "—",
                        fmt::format("{:.4g}", r.real_time_s * 1e3),
                        ratios_row ? "—" : fixed(r.ns_per_item(), 2),
                        std::isfinite(r.items_per_second)
                            ? fmt::format("{:.3g}", r.items_per_second / 1e6)
                            : "—",
                        std::isfinite(ratio) ? fmt::format("{:.2f}", ratio) : "—"});
    }
    page.table({"benchmark", "N", "time [ms]", "ns / particle-step", "M items/s",
                base_family.empty() ? "ratio" : cat("ratio to ", esc(base_family))},
               rows, "Every benchmark of the run.", {false, true, true, true, true, true});
}

}  // namespace

void cost_section(const ReportContext& c, Page& page) {
    page.section("cost", "Cost against the number of particles");
    if (!c.bench) {
        page.html(
            "<p class=\"absent\">Not given (<code>--bench JSON</code>, written by <code>make "
            "bench</code>): no "
            "cost-against-N figure.</p>\n");
        return;
    }
    cost_figure(c, *c.bench, page);
    targets_table(*c.bench, page);
    skipped_table(*c.bench, page);
    benchmarks_table(*c.bench, page);
}

}  // namespace bedload::report

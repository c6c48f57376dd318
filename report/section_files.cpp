#include <fmt/format.h>

#include "report/sections.hpp"

namespace bedload::report {

void figure_files_section(const ReportContext& c, Page& page) {
    page.section("files", "Figure files");
    std::vector<std::vector<std::string>> rows;
    for (const auto& f : c.figures.figures()) rows.push_back({esc(f.title), figure_files(f.name)});
    page.table(
        {"figure", "files"}, rows,
        "Every figure as SVG, PDF and PNG beside its gnuplot script and data, under figures/. "
        "Restyle the "
        "script and run <code>gnuplot NAME.gp</code> in that directory to redraw all three.");
}

}  // namespace bedload::report

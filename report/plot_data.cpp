#include "report/plot_data.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "report/analysis.hpp"

namespace bedload::report {

double profile_top(const RunData* a, const RunData* b) {
    double top = 1.0;
    for (const RunData* r : {a, b})
        if (r) top = std::max(top, r->stats.top());
    return std::ceil((top + 0.5) * 2.0) / 2.0;
}

int write_band(DataFile& df, const Profile& p, bool pdf, double ymax, const std::string& what) {
    const auto& x = pdf ? p.pdf : p.u;
    const auto& se = pdf ? p.pdf_se : p.u_se;
    std::vector<std::vector<std::size_t>> segments(1);
    for (std::size_t i = 0; i < p.bins() && p.y[i] <= ymax; ++i) {
        const bool ok =
            std::isfinite(x[i]) && std::isfinite(se[i]) && (!pdf || p.pdf[i] > 0 || se[i] > 0);
        if (ok)
            segments.back().push_back(i);
        else if (!segments.back().empty())
            segments.emplace_back();
    }
    bool any = false;
    for (const auto& s : segments) any = any || s.size() >= 2;
    if (!any) return -1;
    const int idx =
        df.block(what + fmt::format(": closed polygons of x ± {:g} standard errors", kSigmas));
    for (const auto& s : segments) {
        if (s.size() < 2) continue;
        for (std::size_t i : s)
            df.row({std::max(pdf ? 0.0 : -1e300, x[i] - kSigmas * se[i]), p.y[i]});
        for (auto it = s.rbegin(); it != s.rend(); ++it)
            df.row({x[*it] + kSigmas * se[*it], p.y[*it]});
        df.row(
            {std::max(pdf ? 0.0 : -1e300, x[s.front()] - kSigmas * se[s.front()]), p.y[s.front()]});
        df.gap();
    }
    return idx;
}

std::vector<std::string> sources_of(std::initializer_list<const RunData*> runs) {
    std::vector<std::string> out;
    for (const RunData* r : runs)
        if (r)
            out.push_back(
                fmt::format("{} ({} run, sha256 {})", r->path, r->role, r->sha256.substr(0, 12)));
    return out;
}

Figure new_figure(std::string name, std::string title, int width, int height,
                  std::vector<std::string> sources) {
    Figure f;
    f.name = std::move(name);
    f.title = std::move(title);
    f.width = width;
    f.height = height;
    f.sources = std::move(sources);
    return f;
}

std::string empty_panel(const std::string& why) {
    return fmt::format(
        "unset logscale\nset label 99 \"{}\" at graph 0.5, graph 0.5 center textcolor rgb "
        "\"#888888\"\nplot [0:1] [0:1] -1 notitle\nunset label 99\n",
        why);
}

std::string plot_command(const std::vector<std::string>& plots, const std::string& separator) {
    if (plots.empty()) return empty_panel("no data");
    std::string b = "plot ";
    for (std::size_t i = 0; i < plots.size(); ++i) {
        if (i) b += separator;
        b += plots[i];
    }
    return b + "\n";
}

std::string layer_marks(double ymax) {
    std::string s;
    for (double y : {kNearBedTop, kMiddleTop})
        if (y < ymax)
            s += fmt::format(
                "set arrow from graph 0, first {0} to graph 1, first {0} nohead back lc rgb "
                "\"#b0b0b0\" lw 0.8 dt (3,3)\n",
                y);
    return s;
}

// The single-particle and group uncertainty bands (write_band's data blocks; -1: none),

void add_run_lines(std::vector<std::string>& plots, bool single, RunLine single_line, bool group,
                   RunLine group_line, const char* style, bool titled) {
    auto line = [&](RunLine l, int lt, const char* title) {
        plots.push_back(fmt::format("DATA index {} using {} with {} lt {} {}", l.block, l.columns,
                                    style, lt,
                                    titled ? fmt::format("title \"{}\"", title) : "notitle"));
    };
    if (single) line(single_line, 1, kSingleTitle);
    if (group) line(group_line, 2, kGroupTitle);
}

}  // namespace bedload::report

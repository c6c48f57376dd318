#include "report/figures.hpp"

#include <fmt/format.h>

#include <sstream>

#include "core/scene.hpp"
#include "report/svg.hpp"

namespace bedload::report {

std::string gp_quote(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
    }
    return out + "\"";
}

std::string gnuplot_style() {
    // Okabe-Ito colours (safe for colour-blind readers); 1 = single particle, 2 = group.
    return R"(set encoding utf8
set datafile missing "NaN"
set border 3 lw 0.8 lc rgb "#333333"
set tics nomirror out scale 0.5 textcolor rgb "#222222"
set grid back lc rgb "#e6e6e6" lw 0.6 dt solid
set key noopaque nobox samplen 2.2 spacing 1.1 textcolor rgb "#222222"
set style fill transparent solid 0.22 noborder
set linetype 1 lc rgb "#0072B2" lw 1.6 pt 7 ps 0.45 dt solid
set linetype 2 lc rgb "#D55E00" lw 1.6 pt 5 ps 0.45 dt solid
set linetype 3 lc rgb "#009E73" lw 1.4 pt 9 ps 0.5 dt solid
set linetype 4 lc rgb "#CC79A7" lw 1.4 pt 11 ps 0.5 dt solid
set linetype 5 lc rgb "#E69F00" lw 1.4 pt 13 ps 0.5 dt solid
set linetype 6 lc rgb "#56B4E9" lw 1.4 pt 7 ps 0.5 dt solid
set linetype 7 lc rgb "#000000" lw 1.6 pt 7 ps 0.5 dt solid
set linetype 8 lc rgb "#999999" lw 1.0 pt 7 ps 0.4 dt (4,3)
)";
}

void FigureSet::render(int jobs, const std::string& version) {
    fs::create_directories(dir_);
    std::vector<Job> work;
    for (const Figure& f : figures_) {
        write_text(dir_ / (f.name + ".dat"), f.data);
        std::ostringstream gp;
        gp << "# " << f.title << "\n";
        gp << "# Written by `bedload report` " << version << " from:\n";
        for (const auto& s : f.sources) gp << "#   " << s << "\n";
        gp << "# The data are in " << f.name
           << ".dat (its header names the columns). Restyle this\n"
           << "# script and re-run it with `gnuplot " << f.name << ".gp`: it rewrites " << f.name
           << ".svg,\n"
           << "# " << f.name << ".pdf and " << f.name << ".png beside it.\n";
        gp << "DATA = " << gp_quote(f.name + ".dat") << "\n";
        gp << "do for [FORMAT in \"svg pdf png\"] {\n";
        gp << "reset\n";
        // One figure, three devices: the same proportions and the same type size (8.25 pt).
        gp << fmt::format(
            "if (FORMAT eq \"svg\") {{ set terminal svg size {},{} dynamic enhanced font \"DejaVu "
            "Sans,11\" "
            "linewidth 1 background \"#ffffff\" }}\n",
            f.width, f.height);
        gp << fmt::format(
            "if (FORMAT eq \"pdf\") {{ set terminal pdfcairo size {:.3f}in,{:.3f}in enhanced font "
            "\"DejaVu Sans,8.25\" linewidth 1.5 }}\n",
            f.width / 96.0, f.height / 96.0);
        gp << fmt::format(
            "if (FORMAT eq \"png\") {{ set terminal pngcairo size {},{} enhanced font \"DejaVu "
            "Sans,24.75\" "
            "linewidth 4.5 pointscale 3 background \"#ffffff\" }}\n",
            f.width * 3, f.height * 3);
        gp << "set output " << gp_quote(f.name + ".") << " . FORMAT\n";
        gp << gnuplot_style();
        gp << f.body;
        if (!f.body.empty() && f.body.back() != '\n') gp << "\n";
        gp << "unset output\n}\n";
        write_text(dir_ / (f.name + ".gp"), gp.str());
        const fs::path log = dir_ / (f.name + ".log");
        std::error_code ec;
        fs::remove(log, ec);
        work.push_back(Job{{"gnuplot", f.name + ".gp"}, dir_, log});
    }
    if (find_program("gnuplot").empty())
        throw InputError(
            "gnuplot is not installed (Debian package gnuplot-nox; run scripts/install-deps)");
    const std::vector<int> status = run_parallel(work, jobs);
    for (std::size_t i = 0; i < figures_.size(); ++i) {
        const Figure& f = figures_[i];
        const fs::path log = dir_ / (f.name + ".log");
        std::string first_line;
        if (fs::exists(log)) {
            std::stringstream ss(read_text(log));
            std::string line;
            while (std::getline(ss, line)) {
                // gnuplot reports errors with a caret line; keep the message itself.
                if (line.find("line ") != std::string::npos ||
                    line.find("rror") != std::string::npos) {
                    first_line = line;
                    break;
                }
            }
        }
        for (const char* ext : {".svg", ".pdf", ".png"})
            if (status[i] != 0 || !fs::exists(dir_ / (f.name + ext)) ||
                fs::file_size(dir_ / (f.name + ext)) == 0)
                throw InputError(fmt::format(
                    "gnuplot failed on {}{} (see {})", (dir_ / (f.name + ".gp")).string(),
                    first_line.empty() ? "" : ": " + first_line, log.string()));
        // A clean run leaves no log behind; warnings are kept for the curious.
        if (fs::exists(log) && fs::file_size(log) == 0) fs::remove(log);
    }
}

std::string FigureSet::svg(const std::string& name) const {
    return inline_svg(read_text(dir_ / (name + ".svg")), name);
}

}  // namespace bedload::report

#include "report/plots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <set>

#include "core/physics.hpp"
#include "report/bench_targets.hpp"

namespace bedload::report {

namespace {

// A gnuplot data file of indexed blocks (separated by two blank lines), headed by its figure's
// title.
class DataFile {
  public:
    explicit DataFile(const std::string& title) { comment(title); }
    void comment(const std::string& c) { text_ += "# " + c + "\n"; }
    int block(const std::string& what) {
        if (blocks_ > 0) text_ += "\n\n";
        text_ += fmt::format("# index {}: {}\n", blocks_, what);
        return blocks_++;
    }
    void row(std::initializer_list<double> v) {
        bool first = true;
        for (double x : v) {
            if (!first) text_ += ' ';
            text_ += dat(x);
            first = false;
        }
        text_ += "\n";
    }
    void row_text(const std::string& s) { text_ += s + "\n"; }
    void gap() { text_ += "\n"; }  // a break inside a block: a new polygon or line segment
    const std::string& text() const { return text_; }

  private:
    std::string text_;
    int blocks_ = 0;
};

const char* kY = "{/:Italic y}/{/:Italic d}";
const char* kSingleTitle = "single particle (no collisions)";
const char* kGroupTitle = "group (with collisions)";
constexpr double kSparse = 0.005;  // sensitivity panels draw u/u* only where p >= this

double profile_top(const RunData* a, const RunData* b) {
    double top = 1.0;
    for (const RunData* r : {a, b})
        if (r) top = std::max(top, r->stats.top());
    return std::ceil((top + 0.5) * 2.0) / 2.0;
}

// The ±k standard-error band of one profile column as closed polygons in (x, y/d); -1 if empty.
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

// What every plot writer starts with: the figure's file stem, one-line title, size (px at 96 dpi)
// and inputs, from which FigureSet::render writes the script's header and terminals.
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

// An empty frame saying why: gnuplot refuses a plot whose points are all undefined.
std::string empty_panel(const std::string& why) {
    return fmt::format(
        "unset logscale\nset label 99 \"{}\" at graph 0.5, graph 0.5 center textcolor rgb "
        "\"#888888\"\nplot [0:1] [0:1] -1 notitle\nunset label 99\n",
        why);
}

// "plot a, b, ...", or an empty frame when there is nothing to draw.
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
// drawn first so that the profiles lie on them.
std::vector<std::string> band_plots(int single_band, int group_band) {
    std::vector<std::string> plots;
    if (single_band >= 0)
        plots.push_back(fmt::format("DATA index {} using 1:2 with filledcurves closed lt 1 notitle",
                                    single_band));
    if (group_band >= 0)
        plots.push_back(fmt::format("DATA index {} using 1:2 with filledcurves closed lt 2 notitle",
                                    group_band));
    return plots;
}

}  // namespace

double nice_step(double max, int ticks) {
    if (!(max > 0)) return 1.0;
    const double raw = max / ticks;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
        if (m * mag >= raw) return m * mag;
    return 10.0 * mag;
}

double log_law_over_ustar(const Scene& s, double y_over_d) {
    const double arg = 30.0 * (y_over_d - s.flow.log_origin_d) / s.flow.roughness_d;
    return arg > 1.0 ? std::log(arg) / s.flow.kappa : 0.0;
}

Figure plot_existence(const RunData* single, const RunData* group) {
    Figure f = new_figure(
        "fig7_existence_pdf",
        "Existence probability density of the particle centre against y/d (cf. the paper's fig. 7)",
        560, 540, sources_of({single, group}));
    const double ymax = profile_top(single, group);
    DataFile df(f.title);
    df.comment("p integrates to 1 over y/d; se is the block-to-block standard error of the mean.");
    const int main =
        df.block("columns: y/d, p_single, se_single, p_group, se_group (NaN: not available)");
    const Profile* ps = single ? &single->stats : nullptr;
    const Profile* pg = group ? &group->stats : nullptr;
    const std::size_t bins = ps ? ps->bins() : pg ? pg->bins() : 0;
    for (std::size_t i = 0; i < bins; ++i) {
        const double y = ps ? ps->y[i] : pg->y[i];
        if (y > ymax) break;
        auto at = [&](const Profile* p, const std::vector<double> Profile::*m) {
            return p && i < p->bins() ? (p->*m)[i] : kNaN;
        };
        df.row({y, at(ps, &Profile::pdf), at(ps, &Profile::pdf_se), at(pg, &Profile::pdf),
                at(pg, &Profile::pdf_se)});
    }
    const int bs = ps ? write_band(df, *ps, true, ymax, "single-particle band") : -1;
    const int bg = pg ? write_band(df, *pg, true, ymax, "group band") : -1;
    f.data = df.text();
    std::string b;
    b += fmt::format("set xlabel \"existence probability density  {{/:Italic p}}({})\"\n", kY);
    b += fmt::format("set ylabel \"{}\"\n", kY);
    b += fmt::format("set yrange [0:{}]\nset xrange [0:*]\n", ymax);
    b += "set key top right\n";
    b += layer_marks(ymax);
    std::vector<std::string> plots = band_plots(bs, bg);
    if (ps)
        plots.push_back(fmt::format("DATA index {} using 2:1 with linespoints lt 1 title \"{}\"",
                                    main, kSingleTitle));
    if (pg)
        plots.push_back(fmt::format("DATA index {} using 4:1 with linespoints lt 2 title \"{}\"",
                                    main, kGroupTitle));
    b += plot_command(plots, ", \\\n     ");
    f.body = b;
    return f;
}

Figure plot_velocity(const RunData* single, const RunData* group, const InflectionFit* fit) {
    Figure f =
        new_figure("fig8_velocity",
                   "Mean streamwise particle velocity u/u* against y/d (cf. the paper's fig. 8)",
                   560, 540, sources_of({single, group}));
    const double ymax = profile_top(single, group);
    const Profile* ps = single ? &single->stats : nullptr;
    const Profile* pg = group ? &group->stats : nullptr;
    const Scene* scene = group && group->scene     ? &*group->scene
                         : single && single->scene ? &*single->scene
                                                   : nullptr;
    DataFile df(f.title);
    df.comment("u/u* per height bin (NaN where a bin is empty); se is the block standard error.");
    df.comment(
        "U_fluid/u* is the log law the particles feel (spec 1.1), from the run's effective scene.");
    const int main =
        df.block("columns: y/d, u_single/u*, se_single, u_group/u*, se_group, U_fluid/u*");
    const std::size_t bins = ps ? ps->bins() : pg ? pg->bins() : 0;
    double umin = 1e300, umax = -1e300;
    for (std::size_t i = 0; i < bins; ++i) {
        const double y = ps ? ps->y[i] : pg->y[i];
        if (y > ymax) break;
        auto at = [&](const Profile* p, const std::vector<double> Profile::*m) {
            return p && i < p->bins() ? (p->*m)[i] : kNaN;
        };
        const double us = at(ps, &Profile::u), ug = at(pg, &Profile::u);
        for (double u : {us, ug})
            if (std::isfinite(u)) {
                umin = std::min(umin, u);
                umax = std::max(umax, u);
            }
        df.row({y, us, at(ps, &Profile::u_se), ug, at(pg, &Profile::u_se),
                scene ? log_law_over_ustar(*scene, y) : kNaN});
    }
    const int bs = ps ? write_band(df, *ps, false, ymax, "single-particle band") : -1;
    const int bg = pg ? write_band(df, *pg, false, ymax, "group band") : -1;
    int fit_block = -1;
    if (fit && std::isfinite(fit->break_y) && std::isfinite(fit->change.value)) {
        fit_block = df.block("the group's hinge fit (y/d, u/u*) used by the inflection test");
        for (double y : {fit->lo, fit->break_y, fit->hi})
            df.row({fit->a + fit->b * y + fit->change.value * std::max(0.0, y - fit->break_y), y});
    }
    f.data = df.text();
    if (umin > umax) {
        umin = 0;
        umax = 1;
    }
    std::string b;
    b += "set xlabel \"mean particle velocity  {/:Italic u}/{/:Italic u}_*\"\n";
    b += fmt::format("set ylabel \"{}\"\n", kY);
    b += fmt::format("set yrange [0:{}]\nset xrange [{}:{}]\n", ymax, std::floor(umin - 1.0),
                     std::ceil(umax + 2.5));
    b += "set key bottom right\n";
    b += layer_marks(ymax);
    std::vector<std::string> plots = band_plots(bs, bg);
    if (scene)
        plots.push_back(
            fmt::format("DATA index {} using 6:1 with lines lt 8 title \"fluid, log law {{/:Italic "
                        "U}}/{{/:Italic u}}_*\"",
                        main));
    if (ps)
        plots.push_back(fmt::format("DATA index {} using 2:1 with linespoints lt 1 title \"{}\"",
                                    main, kSingleTitle));
    if (pg)
        plots.push_back(fmt::format("DATA index {} using 4:1 with linespoints lt 2 title \"{}\"",
                                    main, kGroupTitle));
    if (fit_block >= 0)
        plots.push_back(fmt::format(
            "DATA index {} using 1:2 with lines lt 7 lw 1.1 dt (6,3) title \"group, hinge fit\"",
            fit_block));
    b += plot_command(plots, ", \\\n     ");
    f.body = b;
    return f;
}

Figure plot_mechanism(const RunData& group) {
    Figure f = new_figure(
        "mechanism_collisions",
        "Collision frequency and collisional upward momentum flux against height (group run)", 680,
        400, sources_of({&group}));
    const double ymax = profile_top(&group, nullptr);
    double cmax = 0, mmax = 0;
    for (double c : group.collision_rate)
        if (std::isfinite(c)) cmax = std::max(cmax, c);
    for (double m : group.momentum_flux)
        if (std::isfinite(m)) mmax = std::max(mmax, m);
    // The flux in mN/m or uN/m, whichever gives numbers above 1.
    const bool micro = mmax * 1e3 < 1.0;
    const double scale = micro ? 1e6 : 1e3;
    const char* unit = micro ? "µN m^{-1}" : "mN m^{-1}";
    DataFile df(f.title);
    df.comment(
        "collision_rate: collisions per second per metre of bed, by contact height [1/(s m)]");
    df.comment(
        fmt::format("momentum_flux_up: vertical momentum passed upward by collisions [{}] "
                    "(the run file has N/m)",
                    micro ? "uN/m" : "mN/m"));
    const int main = df.block(fmt::format(
        "columns: y/d, collision_rate [1/(s m)], momentum_flux_up [{}]", micro ? "uN/m" : "mN/m"));
    for (std::size_t i = 0; i < group.stats.bins(); ++i) {
        if (group.stats.y[i] > ymax) break;
        const double c = i < group.collision_rate.size() ? group.collision_rate[i] : kNaN;
        const double m = i < group.momentum_flux.size() ? group.momentum_flux[i] * scale : kNaN;
        df.row({group.stats.y[i], c, m});
    }
    f.data = df.text();
    std::string b;
    b += "set multiplot layout 1,2 margins 0.1,0.97,0.15,0.9 spacing 0.09,0\n";
    b += fmt::format("set ylabel \"{}\"\nset yrange [0:{}]\nunset key\n", kY, ymax);
    b += "set xlabel \"collision frequency  [s^{-1} m^{-1}]\"\nset xrange [0:*]\n";
    if (cmax > 0) b += fmt::format("set xtics {:g}\n", nice_step(cmax));
    b += "set title \"(a) collisions, by contact height\" font \",10\"\n";
    b += fmt::format("plot DATA index {} using 2:1 with linespoints lt 2 notitle\n", main);
    b += "set ylabel \"\"\nset format y \"\"\n";
    b += fmt::format("set xlabel \"upward momentum flux  [{}]\"\n", unit);
    if (mmax > 0) b += fmt::format("set xtics {:g}\n", nice_step(mmax * scale));
    b += "set title \"(b) vertical momentum passed upward\" font \",10\"\n";
    b += fmt::format("plot DATA index {} using 3:1 with linespoints lt 3 notitle\n", main);
    b += "unset multiplot\n";
    f.body = b;
    return f;
}

Figure plot_hops(const RunData* single, const RunData* group) {
    Figure f = new_figure(
        "hops_histograms",
        "Hop statistics: distributions of hop height, length, duration and hops per sequence", 680,
        520, sources_of({single, group}));
    DataFile df(f.title);
    df.comment("Densities (integrate to 1 over each variable); the top 0.5 % of the range is cut.");
    struct Panel {
        const char* what;
        const char* xlabel;
        std::vector<double> RunData::*member;
        bool integer;
    };
    const Panel panels[] = {
        {"hop height / d", "hop height  {/:Italic h}/{/:Italic d}", &RunData::hop_height, false},
        {"hop length / d", "hop length  {/:Italic l}/{/:Italic d}", &RunData::hop_length, false},
        {"hop duration [s]", "hop duration  [s]", &RunData::hop_duration, false},
        {"hops per saltation sequence", "hops per sequence (pick-up to stop)",
         &RunData::hops_per_sequence, true},
    };
    std::string b = "set multiplot layout 2,2 margins 0.1,0.97,0.11,0.97 spacing 0.1,0.16\n";
    b += "set ylabel \"density\"\nset yrange [0:*]\n";
    bool first = true;
    for (const Panel& p : panels) {
        std::vector<const std::vector<double>*> samples;
        if (single) samples.push_back(&(single->*p.member));
        if (group) samples.push_back(&(group->*p.member));
        const auto edges = common_edges(samples, p.integer ? 25 : 30, p.integer);
        const int idx =
            df.block(fmt::format("{}: bin centre, density_single, density_group", p.what));
        const Histogram hs = single ? histogram(single->*p.member, edges) : Histogram{};
        const Histogram hg = group ? histogram(group->*p.member, edges) : Histogram{};
        for (std::size_t k = 0; k + 1 < edges.size(); ++k)
            df.row({0.5 * (edges[k] + edges[k + 1]), k < hs.density.size() ? hs.density[k] : kNaN,
                    k < hg.density.size() ? hg.density[k] : kNaN});
        if (edges.empty()) df.row({0, kNaN, kNaN});
        b += fmt::format("set xlabel \"{}\"\n", p.xlabel);
        b += first ? "set key top right\n" : "unset key\n";
        std::vector<std::string> plots;
        if (single)
            plots.push_back(fmt::format("DATA index {} using 1:2 with histeps lt 1 title \"{}\"",
                                        idx, kSingleTitle));
        if (group)
            plots.push_back(fmt::format("DATA index {} using 1:3 with histeps lt 2 title \"{}\"",
                                        idx, kGroupTitle));
        b += plot_command(plots, ", ");
        first = false;
    }
    b += "unset multiplot\n";
    f.data = df.text();
    f.body = b;
    return f;
}

Figure plot_comparisons(const RunData* single, const RunData* group) {
    Figure f = new_figure("published_comparisons",
                          "Transport rate against Meyer-Peter & Mueller (1948), mean particle "
                          "velocity against Fernandez Luque & van Beek (1976)",
                          680, 380, sources_of({single, group}));
    const RunData* ref = group ? group : single;
    const Scene scene = ref && ref->scene ? *ref->scene : Scene{};
    const double s = scene.sediment.specific_gravity, d = scene.sediment.diameter;
    const double scale = std::sqrt((s - 1.0) * kGravity * d * d * d);
    const double ustar = scene.flow.u_star;
    const double tau = ref ? ref->run("tau_star") : kNaN;
    const double usc = critical_u_star(0.05, s, d);
    DataFile df(f.title);
    df.comment(
        fmt::format("s = {}, d = {} m, u* = {} m/s, tau* (count) = {}; q* = q / sqrt((s-1) g d^3)",
                    s, d, ustar, tau));
    const int qb = df.block("tau*, q*_group, se (block standard error)");
    if (group) {
        const Estimate q = block_mean(group->block_transport);
        df.row({tau, group->stat("transport_rate_m2_s") / scale, q.se / scale});
    } else {
        df.row({kNaN, kNaN, kNaN});
    }
    const int ub = df.block("u* [m/s], u_single [m/s], se_single, u_group [m/s], se_group");
    df.row({ustar, single ? single->stat("mean_u_m_s") : kNaN,
            single ? single->stat("mean_u_stderr_m_s") : kNaN,
            group ? group->stat("mean_u_m_s") : kNaN,
            group ? group->stat("mean_u_stderr_m_s") : kNaN});
    f.data = df.text();
    std::string b;
    b += fmt::format("s = {}\nd = {}\ng = {}\nusc = {:.8g}   # u*c from tau*c = 0.05\n", s, d,
                     kGravity, usc);
    b += "mpm(t) = t > 0.047 ? 8.0*(t - 0.047)**1.5 : 0.0\n";
    b += "flvb(u) = u > 0.7*usc ? 11.5*(u - 0.7*usc) : 0.0\n";
    b += "set multiplot layout 1,2 margins 0.1,0.97,0.16,0.9 spacing 0.1,0\n";
    b += "set samples 200\nset key top left\n";
    b += "set title \"(a) transport rate: Meyer-Peter and Müller (1948)\" font \",10\"\n";
    b += "set xlabel \"Shields number  τ_*\"\nset ylabel \"{/:Italic q}_* = {/:Italic q} / "
         "({/:Italic s}-1)^{1/2}{/:Italic g}^{1/2}{/:Italic d}^{3/2}\"\n";
    b += fmt::format("set xrange [0:{}]\nset yrange [0:*]\n",
                     std::isfinite(tau) ? std::max(0.3, 1.4 * tau) : 0.3);
    b += fmt::format(
        "plot mpm(x) with lines lt 7 lw 1.2 title \"MPM: 8(τ_* - 0.047)^{{3/2}}\", \\\n"
        "     DATA index {} using 1:2:3 with yerrorbars lt 2 pt 5 ps 0.9 title \"group run (N from "
        "MPM)\"\n",
        qb);
    b += "set title \"(b) particle velocity: Fernandez Luque and van Beek (1976)\" font \",10\"\n";
    b += "set xlabel \"friction velocity  {/:Italic u}_*  [m/s]\"\nset ylabel \"mean particle "
         "velocity  "
         "[m/s]\"\n";
    b += fmt::format("set xrange [0:{}]\nset yrange [0:*]\n", std::max(0.2, 1.6 * ustar));
    b += fmt::format(
        "plot flvb(x) with lines lt 7 lw 1.2 title \"11.5({{/:Italic u}}_* - 0.7{{/:Italic "
        "u}}_{{*c}})\", \\\n"
        "     DATA index {0} using ($1-0.004):2:3 with yerrorbars lt 1 pt 7 ps 0.9 title \"single "
        "particle\", \\\n"
        "     DATA index {0} using ($1+0.004):4:5 with yerrorbars lt 2 pt 5 ps 0.9 title "
        "\"group\"\n",
        ub);
    b += "unset multiplot\n";
    f.body = b;
    return f;
}

Figure plot_convergence(const RunData* single, const RunData* group) {
    Figure f = new_figure("convergence_blocks",
                          "Block-by-block statistics: mean particle velocity and transport rate",
                          680, 340, sources_of({single, group}));
    DataFile df(f.title);
    const int bs = df.block("single: block, mean u/u*");
    const double us = single && single->scene ? single->scene->flow.u_star : kNaN;
    const double ug = group && group->scene ? group->scene->flow.u_star : kNaN;
    if (single)
        for (std::size_t k = 0; k < single->block_mean_u.size(); ++k)
            df.row({double(k + 1), single->block_mean_u[k] / us});
    if (!single || single->block_mean_u.empty()) df.row({kNaN, kNaN});
    const int bg = df.block("group: block, mean u/u*, q/q_B");
    const double qb = group ? group->run("mpm_rate_m2_s") : kNaN;
    if (group)
        for (std::size_t k = 0; k < group->block_mean_u.size(); ++k)
            df.row({double(k + 1), group->block_mean_u[k] / ug,
                    k < group->block_transport.size() ? group->block_transport[k] / qb : kNaN});
    if (!group || group->block_mean_u.empty()) df.row({kNaN, kNaN, kNaN});
    f.data = df.text();
    std::string b = "set multiplot layout 1,2 margins 0.1,0.97,0.17,0.9 spacing 0.15,0\n";
    b += "set xlabel \"statistics block\"\nset key top right font \",9\"\nset offsets 0, 0, graph "
         "0.25, graph 0.05\n";
    {
        std::size_t blocks = 1;
        for (const RunData* r : {single, group})
            if (r) blocks = std::max(blocks, r->block_mean_u.size());
        b += fmt::format("set xtics {}\n", std::max<std::size_t>(1, (blocks + 7) / 8));
    }
    b += "set title \"(a) mean particle velocity per block\" font \",10\"\n";
    b += "set ylabel \"{/:Italic u}/{/:Italic u}_*\"\n";
    std::vector<std::string> plots;
    if (single)
        plots.push_back(fmt::format("DATA index {} using 1:2 with linespoints lt 1 title \"{}\"",
                                    bs, kSingleTitle));
    if (group)
        plots.push_back(fmt::format("DATA index {} using 1:2 with linespoints lt 2 title \"{}\"",
                                    bg, kGroupTitle));
    b += plot_command(plots, ", ");
    b += "set title \"(b) transport rate per block (group)\" font \",10\"\n";
    b += "set ylabel \"{/:Italic q}/{/:Italic q}_B\"\nunset key\n";
    b += group ? fmt::format("plot DATA index {} using 1:3 with linespoints lt 2 notitle\n", bg)
               : empty_panel("no group run");
    b += "unset multiplot\n";
    f.body = b;
    return f;
}

std::string sweep_symbol(const std::string& key) {
    static const std::map<std::string, std::string> names = {
        {"bed.e", "{/:Italic e}"},
        {"bed.f", "{/:Italic f}"},
        {"particles.e_p", "{/:Italic e}_p"},
        {"particles.f_p", "{/:Italic f}_p"},
        {"particles.pickup_v_ustar", "{/:Italic v}_{pick-up}/{/:Italic u}_*"},
        {"particles.pickup_u_ustar", "{/:Italic u}_{pick-up}/{/:Italic u}_*"},
        {"flow.log_origin_d", "{/:Italic y}_0/{/:Italic d}"},
        {"flow.roughness_d", "{/:Italic k}_s/{/:Italic d}"},
    };
    auto it = names.find(key);
    if (it != names.end()) return it->second;
    std::string out;
    for (char c : key) {
        if (c == '_' || c == '^' || c == '@' || c == '&' || c == '~' || c == '{' || c == '}')
            out += '\\';
        out += c;
    }
    return out;
}

Figure plot_sensitivity(const Sweep& sweep, const RunData* baseline, bool pdf) {
    const int cols = std::min<int>(3, std::max<int>(1, int(sweep.keys.size())));
    const int rows = (int(sweep.keys.size()) + cols - 1) / cols;
    std::vector<std::string> sources;
    if (baseline) sources.push_back(fmt::format("{} (baseline)", baseline->path));
    for (const auto& e : sweep.entries)
        sources.push_back(fmt::format("{} ({} = {})", e.run.path, e.key, e.value));
    Figure f =
        new_figure(pdf ? "sensitivity_existence_pdf" : "sensitivity_velocity",
                   pdf ? "Sensitivity of the existence pdf (fig. 7) to each assumed value"
                       : "Sensitivity of the mean velocity profile (fig. 8) to each assumed value",
                   680, std::max(300, 280 * rows), std::move(sources));
    DataFile df(f.title);
    df.comment(pdf ? "Each block: y/d, p (group run of that sweep point)"
                   : "Each block: y/d, u/u* (group run of that sweep point)");
    df.comment(fmt::format("Velocities only where p >= {:g}: sparser bins are noise.", kSparse));
    double ymax = 1, xmin = 1e300, xmax = -1e300;
    auto add_series = [&](const RunData& r, const std::string& what) {
        const int idx = df.block(what);
        for (std::size_t i = 0; i < r.stats.bins(); ++i) {
            if (pdf && r.stats.y[i] > r.stats.top() + 0.5) break;
            const double v = pdf ? r.stats.pdf[i] : r.stats.pdf[i] >= kSparse ? r.stats.u[i] : kNaN;
            df.row({r.stats.y[i], v});
            if (std::isfinite(v)) {
                xmin = std::min(xmin, v);
                xmax = std::max(xmax, v);
            }
        }
        ymax = std::max(ymax, r.stats.top());
        return idx;
    };
    const int base = baseline && baseline->usable() ? add_series(*baseline, "baseline") : -1;
    std::map<std::string, std::vector<std::pair<int, const SweepEntry*>>> by_key;
    for (const auto& e : sweep.entries)
        if (e.run.usable())
            by_key[e.key].push_back(
                {add_series(e.run, fmt::format("{} = {}", e.key, e.value)), &e});
    ymax = std::ceil((ymax + 0.5) * 2.0) / 2.0;
    f.data = df.text();
    // Row heights: the panels share the figure evenly; the keys name each panel's assumption.
    std::string b = fmt::format(
        "set multiplot layout {},{} margins 0.08,0.98,{:.3f},0.98 spacing 0.06,{:.3f}\n", rows,
        cols, 0.2 / rows, 0.2 / rows);
    b += fmt::format("set yrange [0:{}]\n", ymax);
    b += pdf ? "set key top right font \",8.5\" samplen 1.5 spacing 1.0\n"
             : "set key bottom right font \",8.5\" samplen 1.5 spacing 1.0\n";
    if (xmax > xmin) {
        const double lo = pdf ? 0.0 : std::floor(xmin * 2.0) / 2.0;
        const double hi = pdf ? xmax * 1.05 : std::ceil(xmax * 2.0) / 2.0;
        b += fmt::format("set xrange [{}:{}]\nset xtics {:g}\n", lo, hi,
                         nice_step(hi - lo, pdf ? 4 : 3));
    }
    for (std::size_t k = 0; k < sweep.keys.size(); ++k) {
        const std::string& key = sweep.keys[k];
        const std::string sym = sweep_symbol(key);
        b += k % cols == 0 ? fmt::format("set ylabel \"{}\"\n", kY) : "set ylabel \"\"\n";
        b += pdf ? "set xlabel \"{/:Italic p}\"\n" : "set xlabel \"{/:Italic u}/{/:Italic u}_*\"\n";
        std::vector<std::string> plots;
        if (base >= 0) {
            const double bv = baseline->scene ? scene_value(baseline->scene_yaml, key) : kNaN;
            plots.push_back(fmt::format(
                "DATA index {} using 2:1 with lines lt 7 lw 1.2 title \"{} = {:g} (baseline)\"",
                base, sym, bv));
        }
        int lt = 1;
        for (const auto& [idx, e] : by_key[key]) {
            plots.push_back(
                fmt::format("DATA index {} using 2:1 with lines lt {} title \"{} = {:g}\"", idx,
                            lt == 7 ? 1 : lt, sym, e->value));
            ++lt;
        }
        b += plot_command(plots, ", \\\n     ");
    }
    b += "unset multiplot\n";
    f.body = b;
    return f;
}

Figure plot_pareto(const Study& study) {
    const std::size_t panels = std::min<std::size_t>(4, study.metrics.size());
    const int cols = panels > 1 ? 2 : 1;
    const int rows = int((panels + 1) / 2);
    Figure f = new_figure(
        "accuracy_vs_cost", "Accuracy against cost: error against wall time per simulated second",
        680, panels > 1 ? 300 * rows : 440, {(study.dir / "accuracy.json").string()});
    DataFile df(f.title);
    // Series: one per (integrator, contact timing), points ordered by dt.
    std::map<std::string, std::vector<const StudyRow*>> series;
    for (const auto& r : study.rows) series[r.integrator + ", " + r.contact_timing].push_back(&r);
    for (auto& [name, v] : series)
        std::sort(v.begin(), v.end(),
                  [](const StudyRow* a, const StudyRow* b) { return a->dt < b->dt; });
    std::string b =
        panels > 1
            ? fmt::format("set multiplot layout {},{} margins 0.1,0.97,0.1,0.95 spacing 0.1,0.14\n",
                          rows, cols)
            : "";
    b += "set logscale xy\nset format x \"10^{%L}\"\nset format y \"10^{%L}\"\nset key top right "
         "font \",8\"\n";
    b += "set xlabel \"wall time per simulated second  [s/s]\"\n";
    for (std::size_t m = 0; m < panels; ++m) {
        const std::string& metric = study.metrics[m];
        std::vector<std::string> plots;
        int lt = 1;
        for (const auto& [name, rowsv] : series) {
            const int idx =
                df.block(fmt::format("{}: {}; columns: wall_s_per_sim_s, error, dt", metric, name));
            int n = 0;
            for (const StudyRow* r : rowsv) {
                auto it = r->metrics.find(metric);
                if (it == r->metrics.end() || !(it->second > 0) || !(r->wall_s_per_sim_s > 0))
                    continue;
                df.row({r->wall_s_per_sim_s, it->second, r->dt});
                ++n;
            }
            if (n == 0) df.row({kNaN, kNaN, kNaN});
            plots.push_back(
                fmt::format("DATA index {} using 1:2 with linespoints lt {} title \"{}\"", idx,
                            lt == 8 ? 1 : lt, name));
            ++lt;
        }
        // The Pareto front: points no other point beats in both cost and error.
        std::vector<std::pair<double, double>> pts;
        for (const auto& r : study.rows) {
            auto it = r.metrics.find(metric);
            if (it != r.metrics.end() && it->second > 0 && r.wall_s_per_sim_s > 0)
                pts.push_back({r.wall_s_per_sim_s, it->second});
        }
        std::sort(pts.begin(), pts.end());
        const int front = df.block(fmt::format("{}: Pareto front (wall, error)", metric));
        double best = 1e300;
        int nf = 0;
        for (const auto& [c, e] : pts)
            if (e < best) {
                best = e;
                df.row({c, e});
                ++nf;
            }
        if (nf == 0) df.row({kNaN, kNaN});
        plots.push_back(
            fmt::format("DATA index {} using 1:2 with steps lt 8 title \"Pareto front\"", front));
        const int paper = df.block(
            fmt::format("{}: the paper's setting (RK4, dt = 0.002 s, paper contacts)", metric));
        int np = 0;
        for (const auto& r : study.rows) {
            auto it = r.metrics.find(metric);
            if (r.paper() && it != r.metrics.end() && it->second > 0) {
                df.row({r.wall_s_per_sim_s, it->second});
                ++np;
            }
        }
        if (np == 0)
            df.row({kNaN, kNaN});
        else
            plots.push_back(fmt::format(
                "DATA index {} using 1:2 with points pt 6 ps 2.2 lc rgb \"#000000\" lw 1.5 "
                "title \"the paper's setting\"",
                paper));
        std::string label = metric;
        for (std::size_t p = 0; (p = label.find('_', p)) != std::string::npos; p += 2)
            label.replace(p, 1, "\\_");
        b += fmt::format("set logscale xy\nset ylabel \"{}\"\n", label);
        b += plot_command(plots, ", \\\n     ");
        if (m == 0) b += "unset key\n";
    }
    if (panels > 1) b += "unset multiplot\n";
    f.data = df.text();
    f.body = b;
    return f;
}

// One line per family of particle-step benchmarks measured at two or more N (the sweep,
// ordered timing, the unsorted start, dense, all pairs, each thread count), and the bare
// kernel as a horizontal reference at its reference N, its own points beside it.
Figure plot_cost_vs_n(const Bench& bench) {
    Figure f = new_figure(
        "cost_vs_n", "Cost per particle-step against the number of particles (Google Benchmark)",
        680, 460, {bench.file.string()});
    DataFile df(f.title);
    const std::string bare = bare_family(bench);
    std::map<std::string, std::vector<const BenchRow*>> fam;
    for (const auto& r : bench.rows)
        if (r.n > 0 && std::isfinite(r.ns_per_item()) && particle_step_family(r.base))
            fam[r.family].push_back(&r);
    // Legend titles are taken literally (noenhanced): family names have underscores.
    auto legend = [](const std::string& family) {
        return gp_quote(family.rfind("Step/", 0) == 0 ? family.substr(5) : family) + " noenhanced";
    };
    std::vector<std::string> plots;
    std::map<std::string, int> base_lt;  // the linetype of each family's one-thread line
    int lt = 1;
    double lo = 1e300, hi = 0;
    for (auto& [name, v] : fam) {
        if (v.size() < 2 && (bare.empty() || v.front()->base != bare)) continue;
        std::sort(v.begin(), v.end(),
                  [](const BenchRow* a, const BenchRow* b) { return a->n < b->n; });
        const int idx = df.block(name + ": N, ns per particle-step");
        for (const BenchRow* r : v) {
            df.row({double(r->n), r->ns_per_item()});
            lo = std::min(lo, double(r->n));
            hi = std::max(hi, double(r->n));
        }
        if (!bare.empty() && v.front()->base == bare) {
            plots.push_back(fmt::format(
                "DATA index {} using 1:2 with points pt 6 ps 1.2 lc rgb \"#000000\" title {}", idx,
                legend(name + " (measured N)")));
            continue;
        }
        // More threads: the one-thread family's colour, dashed, open points.
        const auto same = base_lt.find(v.front()->base);
        if (v.front()->threads > 1 && same != base_lt.end()) {
            plots.push_back(fmt::format(
                "DATA index {} using 1:2 with linespoints lt {} dt (5,3) pt 6 ps 0.8 title {}", idx,
                same->second, legend(name)));
            continue;
        }
        base_lt[v.front()->base] = (lt - 1) % 6 + 1;
        plots.push_back(fmt::format("DATA index {} using 1:2 with linespoints lt {} title {}", idx,
                                    (lt - 1) % 6 + 1, legend(name)));
        ++lt;
    }
    if (const BenchRow* ref = bare_reference(bench)) {
        const int idx = df.block(
            fmt::format("{}: the bare kernel's cost at N = {} as a horizontal reference; N, ns",
                        ref->family, ref->n));
        const double ns = ref->ns_per_item();
        if (hi <= 0) lo = hi = double(ref->n);
        df.row({lo / 2, ns});
        df.row({hi * 2, ns});
        plots.push_back(fmt::format(
            "DATA index {} using 1:2 with lines dt 2 lw 2 lc rgb \"#000000\" title \"bare RK4 "
            "kernel at N = {} ({:.3g} ns)\"",
            idx, ref->n, ns));
    }
    if (plots.empty()) {
        df.block("no benchmark carries a particle count");
        df.row({kNaN, kNaN});
    }
    f.data = df.text();
    std::string b = "set logscale xy\nset format x \"10^{%L}\"\nset format y \"10^{%L}\"\n";
    b += "set xlabel \"particles  {/:Italic N}\"\nset ylabel \"wall time per particle-step  "
         "[ns]\"\n";
    b += "set key inside left top Left reverse font \",9\"\n";
    b += plot_command(plots, ", \\\n     ");
    f.body = b;
    return f;
}

}  // namespace bedload::report

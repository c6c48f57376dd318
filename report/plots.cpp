#include "report/plots.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "core/physics.hpp"
#include "report/plot_data.hpp"

namespace bedload::report {

namespace {

// A profile's value in bin i, NaN when there is no profile or no such bin.
double value_at(const Profile* p, std::size_t i, const std::vector<double> Profile::*column) {
    return p && i < p->bins() ? (p->*column)[i] : kNaN;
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
        df.row({y, value_at(ps, i, &Profile::pdf), value_at(ps, i, &Profile::pdf_se),
                value_at(pg, i, &Profile::pdf), value_at(pg, i, &Profile::pdf_se)});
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
    std::vector<std::string> plots;
    add_run_lines(plots, bs >= 0, {bs, "1:2"}, bg >= 0, {bg, "1:2"}, "filledcurves closed", false);
    add_run_lines(plots, ps, {main, "2:1"}, pg, {main, "4:1"}, "linespoints");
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
        "U_fluid/u* is the rough-wall log law the particles feel, from the run's effective scene.");
    const int main =
        df.block("columns: y/d, u_single/u*, se_single, u_group/u*, se_group, U_fluid/u*");
    const std::size_t bins = ps ? ps->bins() : pg ? pg->bins() : 0;
    double umin = 1e300, umax = -1e300;
    for (std::size_t i = 0; i < bins; ++i) {
        const double y = ps ? ps->y[i] : pg->y[i];
        if (y > ymax) break;
        const double us = value_at(ps, i, &Profile::u), ug = value_at(pg, i, &Profile::u);
        for (double u : {us, ug})
            if (std::isfinite(u)) {
                umin = std::min(umin, u);
                umax = std::max(umax, u);
            }
        df.row({y, us, value_at(ps, i, &Profile::u_se), ug, value_at(pg, i, &Profile::u_se),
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
    std::vector<std::string> plots;
    add_run_lines(plots, bs >= 0, {bs, "1:2"}, bg >= 0, {bg, "1:2"}, "filledcurves closed", false);
    if (scene)
        plots.push_back(
            fmt::format("DATA index {} using 6:1 with lines lt 8 title \"fluid, log law {{/:Italic "
                        "U}}/{{/:Italic u}}_*\"",
                        main));
    add_run_lines(plots, ps, {main, "2:1"}, pg, {main, "4:1"}, "linespoints");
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
        add_run_lines(plots, single, {idx, "1:2"}, group, {idx, "1:3"}, "histeps");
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
    add_run_lines(plots, single, {bs, "1:2"}, group, {bg, "1:2"}, "linespoints");
    b += plot_command(plots, ", ");
    b += "set title \"(b) transport rate per block (group)\" font \",10\"\n";
    b += "set ylabel \"{/:Italic q}/{/:Italic q}_B\"\nunset key\n";
    b += group ? fmt::format("plot DATA index {} using 1:3 with linespoints lt 2 notitle\n", bg)
               : empty_panel("no group run");
    b += "unset multiplot\n";
    f.body = b;
    return f;
}

}  // namespace bedload::report

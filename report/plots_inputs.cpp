// The figures of the optional inputs: the sensitivity sweep, the accuracy study and the
// benchmark.
#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "report/bench_targets.hpp"
#include "report/plot_data.hpp"
#include "report/plots.hpp"

namespace bedload::report {

namespace {

constexpr double kSparse = 0.005;  // sensitivity panels draw u/u* only where p >= this

}  // namespace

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

#include "report/report.hpp"

#include <fmt/format.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "core/physics.hpp"
#include "report/analysis.hpp"
#include "report/bench_targets.hpp"
#include "report/checks.hpp"
#include "report/figures.hpp"
#include "report/inputs.hpp"
#include "report/page.hpp"
#include "report/plots.hpp"
#include "report/run_data.hpp"
#include "report/util.hpp"

namespace bedload::report {

namespace {

using json = nlohmann::ordered_json;

// Marks a directory as a bedload report, so a rewrite may clear its generated parts.
constexpr const char* kMarker = ".bedload-report";

std::string esc(const std::string& s) {
    return html_escape(s);
}

std::string first_match(const fs::path& file, const std::string& key) {
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line))
        if (line.rfind(key, 0) == 0) {
            std::string v = line.substr(key.size());
            const auto colon = v.find_first_not_of(" \t:=");
            v = colon == std::string::npos ? "" : v.substr(colon);
            if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
            return v;
        }
    return "";
}

struct Machine {
    std::string host, os, kernel, cpu, memory, gnuplot, chromium;
    unsigned cores = 0;
};

Machine machine() {
    Machine m;
    char host[256] = {};
    if (gethostname(host, sizeof host - 1) == 0) m.host = host;
    m.os = first_match("/etc/os-release", "PRETTY_NAME");
    utsname u{};
    if (uname(&u) == 0) m.kernel = fmt::format("{} {} {}", u.sysname, u.release, u.machine);
    m.cpu = first_match("/proc/cpuinfo", "model name");
    m.cores = std::thread::hardware_concurrency();
    const std::string mem = first_match("/proc/meminfo", "MemTotal");
    if (!mem.empty()) {
        try {
            m.memory = fmt::format("{:.1f} GiB", std::stod(mem) / (1024.0 * 1024.0));
        } catch (const std::exception&) {
            m.memory = mem;
        }
    }
    m.gnuplot = command_line_output({"gnuplot", "--version"});
    return m;
}

std::string chromium_program() {
    for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
        const std::string p = find_program(name);
        if (!p.empty()) return p;
    }
    return "";
}

std::vector<std::string> chromium_args(const std::string& program, const fs::path& profile) {
    return {program,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--no-default-browser-check",
            "--user-data-dir=" + profile.string()};
}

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

std::string pass_html(bool pass) {
    return pass ? "<span class=\"pass\">PASS</span>" : "<span class=\"fail\">FAIL</span>";
}

std::string tick(bool on) {
    return on ? "✓" : "–";
}

std::string scene_link(const RunData& r) {
    return fmt::format("<a href=\"scenes/{}.yaml\">{}</a>", r.role,
                       esc(r.scene_name.empty() ? r.role : r.scene_name));
}

// The effects a run file says ran.
std::set<std::string> effects_of(const RunData& r) {
    std::set<std::string> out;
    std::stringstream ss(r.run_text("effects"));
    std::string e;
    while (std::getline(ss, e, ','))
        if (!e.empty()) out.insert(e);
    return out;
}

const std::vector<std::string>& all_effects() {
    static const std::vector<std::string> v = {"drag",        "added_mass", "gravity",
                                               "bed_rebound", "stopping",   "particle_collisions",
                                               "periodic_x",  "lift",       "turbulence"};
    return v;
}

// Benchmark pairs of an effect switched off against the full set (see docs/report.md).
struct EffectCost {
    std::string effect, family;
    long long n = 0;
    double with_ns = kNaN, without_ns = kNaN;
};

std::vector<EffectCost> effect_costs(const Bench& b) {
    auto split = [](const std::string& s) {
        std::vector<std::string> parts;
        std::stringstream ss(s);
        std::string p;
        while (std::getline(ss, p, '/')) parts.push_back(p);
        return parts;
    };
    auto join = [](const std::vector<std::string>& parts) {
        std::string s;
        for (const auto& p : parts) s += (s.empty() ? "" : "/") + p;
        return s;
    };
    static const std::set<std::string> full = {"all", "full", "full_physics", "all_effects", "on"};
    std::map<std::string, const BenchRow*> refs;  // key: family pattern + N
    struct Off {
        std::string effect, key;
        const BenchRow* row;
    };
    std::vector<Off> offs;
    for (const auto& r : b.rows) {
        auto parts = split(r.family);
        for (std::size_t i = 0; i < parts.size(); ++i) {
            const std::string p = parts[i];
            if (full.count(p)) {
                auto q = parts;
                q[i] = "*";
                refs[join(q) + "#" + std::to_string(r.n)] = &r;
            }
            for (const auto& e : all_effects()) {
                if (p == "no_" + e || p == "without_" + e || p == e + "_off" || p == "off_" + e) {
                    auto q = parts;
                    q[i] = "*";
                    offs.push_back({e, join(q) + "#" + std::to_string(r.n), &r});
                }
            }
        }
    }
    std::vector<EffectCost> out;
    for (const auto& o : offs) {
        auto it = refs.find(o.key);
        if (it == refs.end()) continue;
        EffectCost c;
        c.effect = o.effect;
        c.family = o.key.substr(0, o.key.find('#'));
        c.n = o.row->n;
        c.with_ns = it->second->ns_per_item();
        c.without_ns = o.row->ns_per_item();
        out.push_back(c);
    }
    return out;
}

std::string media_html(const std::optional<Media>& media, Page& page, std::string& strip_ref) {
    std::string out;
    if (!media) return out;
    const std::string cap = fmt::format(
        "The snapshot strip (cf. the paper's fig. 6): consecutive frames of the converged group, "
        "particles numbered, collisions marked where they happen. The bed is drawn schematically: "
        "the model's bed is statistical (each landing meets a fresh patch of grains, spec 1.3). "
        "Rendered by <code>bedload render</code>; files from <code>{}</code>.",
        esc(media->dir.string()));
    strip_ref = page.figure("fig-strip",
                            "<img class=\"strip\" src=\"media/strip.png\" alt=\"snapshot strip\">",
                            cap, "media");
    page.figure(
        "fig-movie",
        "<video controls preload=\"metadata\" poster=\"media/poster.png\" src=\"media/movie.mp4\" "
        "width=\"100%\"></video>"
        "<img class=\"print-only\" src=\"media/poster.png\" alt=\"movie poster frame\">",
        "The movie of the group run (<a href=\"media/movie.mp4\">media/movie.mp4</a>, H.264); in "
        "print, its "
        "poster frame.",
        "media");
    return out;
}

}  // namespace

ReportResult write_report(const ReportOptions& o) {
    auto progress = [&](double f) {
        if (o.progress) o.progress(f);
    };
    progress(0.0);
    // Every input is read and checked before anything is written.
    RunData single = load_run(o.single, "single");
    RunData group = load_run(o.group, "group");
    if (single.mode != "single")
        throw InputError(
            fmt::format("--single {}: a {}-mode run; --single takes the single-particle run",
                        o.single, single.mode));
    if (group.mode != "group")
        throw InputError(fmt::format("--group {}: a {}-mode run; --group takes the group run",
                                     o.group, group.mode));
    std::optional<Media> media;
    std::optional<Study> study;
    std::optional<Sweep> sweep;
    std::optional<std::vector<CheckRow>> hard;
    std::optional<Bench> bench;
    if (o.media) media = load_media(*o.media);
    if (o.study) study = load_study(*o.study);
    if (o.sweep) sweep = load_sweep(*o.sweep);
    if (o.checks) hard = load_checks(*o.checks);
    if (o.bench) bench = load_bench(*o.bench);
    if (o.out.empty()) throw InputError("-o: no output directory given");
    progress(0.05);

    const fs::path out = o.out;
    if (fs::exists(out) && !fs::is_directory(out))
        throw InputError(fmt::format("-o {}: exists and is not a directory", o.out));
    if (fs::exists(out) && !fs::is_empty(out) && !fs::exists(out / kMarker))
        throw InputError(fmt::format(
            "-o {}: a non-empty directory that is not a bedload report; choose another", o.out));
    fs::create_directories(out);
    write_text(out / kMarker,
               "written by bedload report; its figures/, media/ and scenes/ are regenerated\n");
    std::error_code ec;
    for (const char* sub : {"figures", "media", "scenes", ".work"}) fs::remove_all(out / sub, ec);
    for (const char* f : {"index.html", "report.pdf", "summary.json", "failed-checks.txt"})
        fs::remove(out / f, ec);
    fs::create_directories(out / "figures");
    fs::create_directories(out / "scenes");
    fs::create_directories(out / ".work");
    for (const RunData* r : {&single, &group})
        if (!r->scene_yaml.empty()) write_text(out / "scenes" / (r->role + ".yaml"), r->scene_yaml);
    if (media) {
        fs::create_directories(out / "media");
        for (const auto& p : {media->strip, media->movie, media->poster})
            fs::copy_file(p, out / "media" / p.filename(), fs::copy_options::overwrite_existing);
    }

    const RunData* S = single.usable() ? &single : nullptr;
    const RunData* G = group.usable() ? &group : nullptr;
    ReportResult result;
    for (const RunData* r : {&single, &group})
        if (!r->usable())
            result.unusable_runs.push_back(
                fmt::format("{} ({}): {}", r->path, r->role, r->problem()));
    if (sweep) {
        if (sweep->baseline && !sweep->baseline->usable())
            result.unusable_runs.push_back(fmt::format(
                "{} (sweep baseline): {}", sweep->baseline->path, sweep->baseline->problem()));
        for (const auto& e : sweep->entries)
            if (!e.run.usable())
                result.unusable_runs.push_back(fmt::format("{} (sweep {} = {}): {}", e.run.path,
                                                           e.key, e.value, e.run.problem()));
    }

    // ---- Numbers.
    const double ustar_s = S && S->scene ? S->scene->flow.u_star : kNaN;
    const double ustar_g = G && G->scene ? G->scene->flow.u_star : kNaN;
    FindingInputs fi;
    fi.single = S ? &S->stats : nullptr;
    fi.group = G ? &G->stats : nullptr;
    fi.single_problem = S ? "" : "the single-particle run is " + single.problem();
    fi.group_problem = G ? "" : "the group run is " + group.problem();
    if (S) {
        fi.single_max_hop = describe(S->hop_height).max;
        fi.single_mean_u = {S->stat("mean_u_m_s") / ustar_s, S->stat("mean_u_stderr_m_s") / ustar_s,
                            "blocks"};
    }
    if (G) {
        fi.group_max_hop = describe(G->hop_height).max;
        fi.group_mean_u = {G->stat("mean_u_m_s") / ustar_g, G->stat("mean_u_stderr_m_s") / ustar_g,
                           "blocks"};
    }
    const std::vector<Finding> findings = evaluate_findings(fi);
    const InflectionFit fit = G ? fit_inflection(G->stats) : InflectionFit{};
    result.findings = int(findings.size());
    for (const auto& f : findings) result.findings_reproduced += f.verdict == Verdict::reproduced;

    // ---- Checks.
    std::vector<CheckRow> checks;
    for (const RunData* r : {&single, &group})
        for (auto& c : run_checks(*r)) checks.push_back(c);
    std::vector<DeterminismResult> det;
    for (const RunData* r : {&single, &group}) {
        det.push_back(determinism_check(*r, out / ".work", o.rerun_limit_s));
        checks.push_back(det.back().row);
        progress(0.1 + 0.1 * double(det.size()));
    }
    if (sweep) {
        for (const auto& e : sweep->entries) {
            CheckRow c;
            c.source = "sweep";
            c.name = fmt::format("{} = {:g}", e.key, e.value);
            c.check = "sweep run completed";
            c.value = e.run.status;
            c.tolerance = "complete";
            c.pass = e.run.complete;
            c.note = e.run.complete ? "" : e.run.problem();
            checks.push_back(c);
            if (e.run.complete && e.run.group())
                for (auto& rc : run_checks(e.run))
                    if (rc.check.rfind("no NaN", 0) == 0 || rc.check.rfind("momentum", 0) == 0 ||
                        rc.check.rfind("no collision", 0) == 0) {
                        rc.source = "sweep";
                        rc.name = c.name;
                        checks.push_back(rc);
                    }
        }
    }
    if (hard)
        for (const auto& c : *hard) checks.push_back(c);
    for (const auto& c : checks) {
        ++result.checks;
        if (!c.pass) {
            ++result.checks_failed;
            result.failed.push_back({c.source, c.name, c.check, c.value, c.tolerance, false});
        }
    }

    // ---- Figures.
    FigureSet figs(out / "figures");
    figs.add(plot_existence(S, G));
    figs.add(plot_velocity(S, G, G ? &fit : nullptr));
    if (G) figs.add(plot_mechanism(*G));
    figs.add(plot_hops(S, G));
    figs.add(plot_comparisons(S, G));
    figs.add(plot_convergence(S, G));
    const RunData* sweep_base = nullptr;
    if (sweep) {
        sweep_base = sweep->baseline ? &*sweep->baseline : G;
        if (sweep_base && !sweep_base->usable()) sweep_base = nullptr;
        figs.add(plot_sensitivity(*sweep, sweep_base, true));
        figs.add(plot_sensitivity(*sweep, sweep_base, false));
    }
    if (study) figs.add(plot_pareto(*study));
    if (bench) figs.add(plot_cost_vs_n(*bench));
    progress(0.35);
    figs.render(std::max(1, o.jobs), BEDLOAD_VERSION);
    progress(0.6);
    auto svg = [&](const std::string& name) { return figs.svg(name); };
    auto files = [&](const std::string& name) {
        return fmt::format(
            " <span class=\"files\">Files: <a href=\"figures/{0}.svg\">svg</a> · "
            "<a href=\"figures/{0}.pdf\">pdf</a> · <a href=\"figures/{0}.png\">png</a> · "
            "<a href=\"figures/{0}.gp\">gnuplot script</a> · <a href=\"figures/{0}.dat\">data</a>"
            "</span>",
            name);
    };

    // ---- The page.
    const Machine mc = machine();
    const std::string chromium = chromium_program();
    const std::string chromium_version =
        chromium.empty() ? "" : command_line_output({chromium, "--version"});
    const std::string now = utc_now();
    Page page;
    const Scene* gs = group.scene ? &*group.scene : nullptr;
    const Scene* ss = single.scene ? &*single.scene : nullptr;

    // Header and summary.
    std::string header;
    header += "<h1>Bed-load particles as a granular material — validation report</h1>\n";
    header +=
        "<p class=\"subtitle\">A reproduction of Gotoh, Tsujimoto &amp; Nakagawa, <i>Numerical "
        "analysis of "
        "the dynamics of bed-load particles as granular material</i> (JSCE), table-1 case, by "
        "<code>bedload</code></p>\n";
    header += fmt::format(
        "<p class=\"meta\">Generated {} on {} · code {} · single run <code>{}</code> · group run "
        "<code>{}</code></p>\n",
        esc(now), esc(mc.host), esc(BEDLOAD_VERSION), esc(single.path), esc(group.path));
    for (const auto& u : result.unusable_runs)
        header += fmt::format(
            "<div class=\"banner bad\"><b>Incomplete or failed run, left out of every figure and "
            "average:</b> {}</div>\n",
            esc(u));
    {
        const bool checks_ok = result.checks_failed == 0;
        header += "<div class=\"summary\">";
        header += fmt::format(
            "<div class=\"card\"><span class=\"big\">{} of {}</span>findings of the paper "
            "reproduced (<a href=\"#findings\">§ findings</a>)</div>",
            result.findings_reproduced, result.findings);
        header += fmt::format(
            "<div class=\"card{}\"><span class=\"big\">{} of {}</span>checks pass "
            "(<a href=\"#checks\">§ checks</a>)</div>",
            checks_ok ? "" : " bad", result.checks - result.checks_failed, result.checks);
        header += fmt::format(
            "<div class=\"card\"><span class=\"big\">N = {}</span>particles, L = {} m "
            "(group)</div>",
            G ? fmt::format("{:.0f}", G->run("N")) : "—", G ? fixed(G->run("L_m"), 4) : "—");
        header += fmt::format(
            "<div class=\"card\"><span class=\"big\">{}</span>collisions per second "
            "(group)</div>",
            G ? fixed(G->stat("collisions_per_second"), 2) : "—");
        header += "</div>\n";
    }

    // 1. Provenance.
    page.section("provenance", "Provenance");
    page.para(
        "Every number and figure in this report is computed from the run files below when the "
        "report is "
        "written; nothing is typed in. Each run's effective scene (after <code>--set</code>, with "
        "every "
        "<code>auto</code> value resolved, and its seed) is linked; <code>bedload run RUN.h5 -o "
        "NEW.h5</code> "
        "re-runs it.");
    {
        std::vector<std::vector<std::string>> rows;
        std::vector<std::string> cls;
        auto add = [&](const RunData& r) {
            rows.push_back({esc(r.role),
                            fmt::format("<code>{}</code><br><span class=\"mono\">sha256 {}…</span>",
                                        esc(r.path), r.sha256.substr(0, 16)),
                            esc(r.code_version), scene_link(r),
                            fmt::format("{:.0f}", r.run("seed")),
                            r.complete ? esc(r.status) : fmt::format("<b>{}</b>", esc(r.problem())),
                            fmt::format("{:.0f}", r.run("N")),
                            r.group() ? fixed(r.run("L_m"), 5) : "—", num(r.run("t_end_s"), 4),
                            fmt::format("{:.0f}", r.run("steps")), num(r.time("wall_s"), 3)});
            cls.push_back(r.usable() ? "" : "bad");
        };
        add(single);
        add(group);
        if (sweep) {
            if (sweep->baseline) add(*sweep->baseline);
            for (const auto& e : sweep->entries) add(e.run);
        }
        page.table({"run", "file", "code", "scene", "seed", "status", "N", "L [m]", "simulated [s]",
                    "steps", "wall [s]"},
                   rows, "The run files. Red: incomplete or failed, shown but never averaged in.",
                   {false, false, false, false, true, false, true, true, true, true, true}, cls);
        if (sweep) {
            if (sweep->baseline && !sweep->baseline->scene_yaml.empty())
                write_text(out / "scenes" / (sweep->baseline->role + ".yaml"),
                           sweep->baseline->scene_yaml);
            for (const auto& e : sweep->entries)
                if (!e.run.scene_yaml.empty())
                    write_text(out / "scenes" / (e.run.role + ".yaml"), e.run.scene_yaml);
        }
    }
    {
        std::vector<std::vector<std::string>> rows = {
            {"report written", esc(now)},
            {"report code", esc(BEDLOAD_VERSION)},
            {"machine", esc(mc.host)},
            {"system", esc(mc.os + (mc.kernel.empty() ? "" : ", " + mc.kernel))},
            {"processor", esc(fmt::format("{} ({} hardware threads){}", mc.cpu, mc.cores,
                                          mc.memory.empty() ? "" : ", " + mc.memory + " memory"))},
            {"figures", esc(mc.gnuplot.empty() ? "gnuplot" : mc.gnuplot)},
            {"PDF", esc(chromium_version.empty() ? (o.pdf ? "Chromium" : "not printed (--no-pdf)")
                                                 : chromium_version + " (headless print)")},
        };
        auto opt = [&](const char* name, const std::optional<std::string>& v,
                       const std::string& what) {
            rows.push_back({name, v ? fmt::format("<code>{}</code> — {}", esc(*v), what)
                                    : std::string("<span class=\"absent\">not given</span>")});
        };
        opt("--media", o.media, "strip.png, movie.mp4, poster.png (copied to media/)");
        opt("--study", o.study, study ? fmt::format("{} study points", study->rows.size()) : "");
        opt("--sweep", o.sweep, sweep ? fmt::format("{} sweep runs", sweep->entries.size()) : "");
        opt("--checks", o.checks, hard ? fmt::format("{} hard-case checks", hard->size()) : "");
        opt("--bench", o.bench,
            bench ? fmt::format("{} benchmarks{}{}", bench->rows.size(),
                                bench->date.empty() ? "" : ", run " + bench->date,
                                bench->host.empty() ? "" : " on " + bench->host)
                  : "");
        page.table({"item", "value"}, rows,
                   "Where and how this report was made, and its optional inputs.");
    }

    // 2. The model.
    page.section("model", "The model in brief");
    page.para(
        "Uniform spheres of diameter <i>d</i> saltate in a vertical plane one grain thick over a "
        "fixed, "
        "irregular bed, driven by the mean flow of a rough-wall log law (clear-water "
        "approximation: the "
        "particles do not change the flow). Each particle obeys eqs. 1–3 of the paper: drag with "
        "<i>C</i><sub>D</sub> = <i>C</i><sub>D∞</sub> + 24/Re, added mass and buoyant weight, "
        "integrated "
        "with Runge–Kutta at the paper's Δ<i>t</i>. A bed contact maps the velocity through a "
        "virtual "
        "rebound plane of inclination α (eq. 4: <i>e</i> on the tangential, <i>f</i> on the normal "
        "component); the saltation stops when the outgoing vertical speed cannot climb a 0.1 "
        "<i>d</i> "
        "protrusion. In the group run, particles collide as disks (eqs. 5–10: contact point by "
        "linear "
        "interpolation, tangential part of the relative velocity times <i>e</i><sub>p</sub>, "
        "normal part "
        "times −<i>f</i><sub>p</sub>, applied only to approaching pairs), x is periodic, and the "
        "particle "
        "count follows the paper's flow chart: a single-particle pre-run, then <i>N</i> from the "
        "Meyer-Peter &amp; Müller rate, with <i>L</i> adjusted so that <i>N</i> is an integer.");
    page.para(
        "The paper leaves several values open. Each is a config value, marked "
        "<span class=\"assumption\">assumption</span> below; the sensitivity panel "
        "(<a href=\"#sensitivity\">§ sensitivity</a>) shows what varying it changes.");
    {
        std::vector<std::vector<std::string>> rows;
        const std::string A = " <span class=\"assumption\">assumption</span>";
        auto both = [&](auto get) -> std::pair<std::string, std::string> {
            return {ss ? get(*ss) : "—", gs ? get(*gs) : "—"};
        };
        auto add = [&](const std::string& what, const std::string& sym, auto get,
                       const std::string& source) {
            const auto [a, b] = both(get);
            rows.push_back({what, sym, a, b, source});
        };
        auto numf = [](double v, const char* unit = "") { return fmt::format("{:g}{}", v, unit); };
        add(
            "grain diameter", "<i>d</i>",
            [&](const Scene& s) { return numf(s.sediment.diameter, " m"); },
            "table 1 (glass beads)");
        add(
            "specific gravity", "<i>s</i> = σ/ρ",
            [&](const Scene& s) { return numf(s.sediment.specific_gravity); }, "table 1");
        add(
            "water density", "ρ", [&](const Scene& s) { return numf(s.fluid.density, " kg/m³"); },
            "spec 1.7");
        add(
            "kinematic viscosity", "ν",
            [&](const Scene& s) { return numf(s.fluid.viscosity, " m²/s"); },
            "not in the paper" + A);
        add(
            "friction velocity (drives the flow)", "<i>u</i><sub>*</sub>",
            [&](const Scene& s) { return numf(s.flow.u_star, " m/s"); }, "table 1");
        add(
            "Shields number (drives the MPM count)", "τ<sub>*</sub>",
            [&](const Scene& s) {
                return s.flow.tau_star ? numf(*s.flow.tau_star) : std::string("from u*");
            },
            "table 1");
        add(
            "depth, slope, mean velocity (informational)",
            "<i>h</i>, <i>I</i><sub>e</sub>, <i>U</i><sub>m</sub>",
            [&](const Scene& s) {
                return fmt::format(
                    "{}, {}, {}", s.flow.depth ? numf(*s.flow.depth, " m") : "—",
                    s.flow.slope ? numf(*s.flow.slope) : "—",
                    s.flow.mean_velocity ? numf(*s.flow.mean_velocity, " m/s") : "—");
            },
            "table 1");
        add(
            "von Kármán constant", "κ", [&](const Scene& s) { return numf(s.flow.kappa); },
            "spec 1.1");
        add(
            "roughness height", "<i>k</i><sub>s</sub>/<i>d</i>",
            [&](const Scene& s) { return numf(s.flow.roughness_d); }, "spec 1.1" + A);
        add(
            "log-law origin below the crests", "<i>y</i><sub>0</sub>/<i>d</i>",
            [&](const Scene& s) { return numf(s.flow.log_origin_d); },
            "spec 1.1 (published 0.15–0.3 d)" + A);
        add(
            "drag coefficient, Re → ∞", "<i>C</i><sub>D∞</sub>",
            [&](const Scene& s) { return numf(s.sediment.drag_coefficient_inf); }, "paper, eq. 3");
        add(
            "added-mass coefficient", "<i>C</i><sub>M</sub>",
            [&](const Scene& s) { return numf(s.sediment.added_mass_coefficient); }, "paper");
        add(
            "integrator", "", [&](const Scene& s) { return to_string(s.numerics.integrator); },
            "paper: “Runge–Kutta”; classical RK4" + A);
        add(
            "time step", "Δ<i>t</i>", [&](const Scene& s) { return numf(s.numerics.dt, " s"); },
            "paper");
        add(
            "contact timing", "",
            [&](const Scene& s) { return to_string(s.numerics.collision_timing); },
            "paper's method = paper");
        add(
            "bed rebound model", "α",
            [&](const Scene& s) {
                return s.bed.model == BedModel::geometric
                           ? fmt::format("geometric, λ = {:g}, jitter {:g} d", s.bed.spacing_d,
                                         s.bed.jitter_d)
                           : fmt::format("uniform, |α| ≤ {:g}°", s.bed.alpha_max_deg);
            },
            "spec 1.3 (the paper does not print α's distribution)" + A);
        add(
            "bed restitution, tangential", "<i>e</i>",
            [&](const Scene& s) { return numf(s.bed.e); }, "spec 1.7" + A);
        add(
            "bed restitution, normal", "<i>f</i>", [&](const Scene& s) { return numf(s.bed.f); },
            "spec 1.7" + A);
        add(
            "stop threshold protrusion", "",
            [&](const Scene& s) { return numf(s.bed.stop_protrusion_d, " d"); },
            "paper; effective gravity (s−1)/(s+C<sub>M</sub>) in v<sub>stop</sub>" + A);
        add(
            "particle restitution, tangential", "<i>e</i><sub>p</sub>",
            [&](const Scene& s) { return numf(s.particles.e_p); }, "spec 1.7" + A);
        add(
            "particle restitution, normal", "<i>f</i><sub>p</sub>",
            [&](const Scene& s) { return numf(s.particles.f_p); }, "spec 1.7" + A);
        add(
            "elastic below normal approach speed", "",
            [&](const Scene& s) { return numf(s.particles.elastic_below, " m/s"); },
            "inelastic-collapse remedy, spec 1.4" + A);
        add(
            "pick-up: centre height, velocity", "",
            [&](const Scene& s) {
                return fmt::format("y = {:g} d, (u, v) = ({:g}, {:g}) u*", s.particles.pickup_y_d,
                                   s.particles.pickup_u_ustar, s.particles.pickup_v_ustar);
            },
            "spec 1.6" + A);
        add(
            "particle count, domain length", "<i>N</i>, <i>L</i>",
            [&](const Scene& s) {
                return fmt::format(
                    "{}, {}", s.particles.count ? std::to_string(*s.particles.count) : "auto",
                    s.domain.length ? fmt::format("{:.5f} m", *s.domain.length) : "auto");
            },
            "MPM and the pre-run mean velocity ū<sub>pre</sub> (our reading)" + A);
        add(
            "effects", "",
            [&](const Scene& s) {
                std::string e;
                for (const auto& n : s.effects.names()) e += (e.empty() ? "" : ", ") + n;
                return e;
            },
            "spec 2");
        add(
            "seed, statistics bins", "",
            [&](const Scene& s) {
                return fmt::format("{}, {:g} d", s.run.seed, s.stats.bin_width_d);
            },
            "");
        page.table(
            {"quantity", "symbol", "single run", "group run", "source"}, rows,
            "Every value the runs used, from their effective scenes. Stopped particles in the "
            "group run are "
            "relaunched from the bed at the same x with the pick-up velocity, so N stays constant "
            "(assumption, spec 1.6).");
    }
    if (gs || ss) {
        const Scene& sc = gs ? *gs : *ss;
        const Derived dv = derive(sc);
        std::vector<std::vector<std::string>> rows;
        auto mismatch = [](double stated, double derived) {
            return std::fabs(stated - derived) > 0.05 * std::fabs(derived)
                       ? fmt::format(" <span class=\"assumption\">differs by {:.0f} %</span>",
                                     100.0 * (stated - derived) / derived)
                       : std::string();
        };
        rows.push_back({"settling speed", "<i>w</i><sub>s</sub>",
                        fmt::format("{:.4f} m/s", dv.settling_speed), ""});
        rows.push_back({"drag relaxation time at w<sub>s</sub>", "τ<sub>p</sub>",
                        fmt::format("{:.4g} s (Δt/τ<sub>p</sub> = {:.3f})", dv.relaxation_time,
                                    sc.numerics.dt / dv.relaxation_time),
                        ""});
        rows.push_back({"stop speed", "<i>v</i><sub>stop</sub>",
                        fmt::format("{:.4f} m/s", dv.stop_speed), ""});
        rows.push_back({"Shields number from u*", "<i>u</i><sub>*</sub>²/((s−1)gd)",
                        fmt::format("{:.3f}", dv.tau_star_from_u_star),
                        sc.flow.tau_star
                            ? fmt::format("table: {:g}{}", *sc.flow.tau_star,
                                          mismatch(*sc.flow.tau_star, dv.tau_star_from_u_star))
                            : ""});
        if (dv.u_star_from_depth_slope)
            rows.push_back({"friction velocity from depth and slope", "√(g h I<sub>e</sub>)",
                            fmt::format("{:.4f} m/s", *dv.u_star_from_depth_slope),
                            fmt::format("table: {:g} m/s{}", sc.flow.u_star,
                                        mismatch(sc.flow.u_star, *dv.u_star_from_depth_slope))});
        if (dv.mean_velocity_from_log_law)
            rows.push_back(
                {"depth-averaged log law", "<i>U</i><sub>m</sub>",
                 fmt::format("{:.3f} m/s", *dv.mean_velocity_from_log_law),
                 sc.flow.mean_velocity
                     ? fmt::format("table: {:g} m/s{}", *sc.flow.mean_velocity,
                                   mismatch(*sc.flow.mean_velocity, *dv.mean_velocity_from_log_law))
                     : ""});
        rows.push_back({"Meyer-Peter &amp; Müller rate", "<i>q</i><sub>B</sub>",
                        num(dv.mpm_rate, 5) + " m²/s",
                        fmt::format("at τ<sub>*</sub> = {:g}", dv.tau_star)});
        page.table({"derived quantity", "symbol", "value", "note"}, rows,
                   "Quantities derived from the group scene. Table 1 of the paper is not "
                   "self-consistent (spec 1.7): "
                   "the flow follows u* = 11.6 cm/s, the particle count τ* = 0.16.");
    }

    // 3. The paper's figures.
    page.section("figures", "The paper's figures");
    std::string strip_ref;
    page.subsection("Fig. 6: the particle group in motion");
    if (media) {
        media_html(media, page, strip_ref);
    } else {
        page.html(
            "<p class=\"absent\">No media given (<code>--media DIR</code> with strip.png, "
            "movie.mp4 and "
            "poster.png, written by <code>bedload render</code>): the snapshot strip and the movie "
            "are not part "
            "of this report.</p>\n");
    }
    const std::string band = fmt::format(
        "Bands: ±{:g} block standard errors (the spread between the statistics "
        "blocks of each run, over √K).",
        kSigmas);
    auto unusable_note = [&]() {
        std::string s;
        for (const RunData* r : {&single, &group})
            if (!r->usable())
                s += fmt::format(" <span class=\"bad\">The {} run is left out: {}.</span>", r->role,
                                 esc(r->problem()));
        return s;
    };
    page.subsection("Fig. 7: existence probability density");
    const std::string fig7 = page.figure(
        "fig-existence", svg("fig7_existence_pdf"),
        fmt::format(
            "Existence probability density of the particle centre, p(y/d), for the group run with "
            "collisions and the single-particle run (cf. the paper's fig. 7). {} Dotted lines: the "
            "layers of "
            "the findings' tests (near-bed below y/d = {:g}, middle to {:g}).{}{}",
            band, kNearBedTop, kMiddleTop, unusable_note(), files("fig7_existence_pdf")),
        "plot half");
    page.subsection("Fig. 8: mean particle velocity");
    const std::string fig8 =
        page.figure("fig-velocity", svg("fig8_velocity"),
                    fmt::format("Mean streamwise particle velocity u/u* per height bin, both runs "
                                "(cf. the paper's fig. 8), "
                                "with the log-law fluid velocity the particles feel. {} Dashed: "
                                "the group's two-segment fit "
                                "used by the inflection test.{}{}",
                                band, unusable_note(), files("fig8_velocity")),
                    "plot half");
    page.para(fmt::format(
        "The paper's experimental points in figs. 7–8 are not in its text, so none are drawn. "
        "{} and {} compare the two simulations, as the paper does; § findings states whether each "
        "of its observations appears here.",
        fig7, fig8));

    // 4. Mechanism.
    page.section("mechanism", "The mechanism: collisions pass momentum upward");
    if (G) {
        double flux = 0, rate = 0;
        for (double m : G->momentum_flux) flux += std::isfinite(m) ? m : 0;
        for (double c : G->collision_rate) rate += std::isfinite(c) ? c : 0;
        const Scene& sc = *G->scene;
        const double weight = G->run("N") * (sc.sediment.specific_gravity - 1.0) *
                              sc.fluid.density * kGravity * kShape3 *
                              std::pow(sc.sediment.diameter, 3) / G->run("L_m");
        // Height below which half of the collisions happen.
        double half = kNaN, acc = 0;
        for (std::size_t i = 0; i < G->collision_rate.size(); ++i) {
            acc += G->collision_rate[i];
            if (acc >= 0.5 * rate) {
                half = G->stats.y[i];
                break;
            }
        }
        const std::string mech = page.next_figure();
        page.para(fmt::format(
            "The paper's explanation of its figs. 6–8: a particle rising from the bed and one "
            "falling from above "
            "meet in the middle of the layer and exchange vertical momentum, so one is sent higher "
            "than a single "
            "particle ever goes while the other falls back early. {} shows where collisions happen "
            "in the group "
            "run and how much vertical momentum they pass upward. Over the run there were {:.0f} "
            "collisions "
            "({:.3g} per second, {:.3g} s<sup>−1</sup> per metre of bed), half of them with the "
            "contact below "
            "y/d = {:.2f}. Collisions pass {:.3g} mN/m of vertical momentum upward, {:.1f} % of "
            "the immersed "
            "weight of the moving grains ({:.3g} mN/m per metre of bed). Bed impacts: {:.0f}; "
            "stops and "
            "relaunches: {:.0f}; inelastic-collapse fallbacks: {:.0f}.",
            mech, G->count("particle_collisions"), G->stat("collisions_per_second"), rate, half,
            flux * 1e3, 100.0 * flux / weight, weight * 1e3, G->count("bed_impacts"),
            G->count("relaunches"), G->count("elastic_fallbacks")));
        page.figure(
            "fig-mechanism", svg("mechanism_collisions"),
            "Collisions in the group run by the height of the contact point: (a) frequency per "
            "second and "
            "metre of bed; (b) vertical momentum passed upward per second and metre of bed." +
                files("mechanism_collisions"));
    } else {
        page.html(fmt::format("<p class=\"bad\">Not shown: the group run is {}.</p>\n",
                              esc(group.problem())));
    }

    // 5. Hop statistics.
    page.section("hops", "Hop statistics");
    {
        struct Q {
            const char* name;
            std::vector<double> RunData::*m;
            int dec;
        };
        const Q qs[] = {{"hop height h/d", &RunData::hop_height, 2},
                        {"hop length l/d", &RunData::hop_length, 1},
                        {"hop duration [s]", &RunData::hop_duration, 3},
                        {"hops per sequence", &RunData::hops_per_sequence, 1}};
        std::vector<std::vector<std::string>> rows;
        std::vector<std::string> cls;
        for (const RunData* r : {&single, &group}) {
            for (const Q& q : qs) {
                if (!r->usable()) continue;
                const Distribution d = describe(r->*q.m);
                rows.push_back({esc(r->role), q.name, fmt::format("{}", d.n), fixed(d.mean, q.dec),
                                fixed(d.sd, q.dec), fixed(d.p10, q.dec), fixed(d.median, q.dec),
                                fixed(d.p90, q.dec), fixed(d.max, q.dec)});
                cls.push_back("");
            }
            if (!r->usable()) {
                rows.push_back({esc(r->role), "<b>left out</b>", "—", "—", "—", "—", "—", "—",
                                esc(r->problem())});
                cls.push_back("bad");
            }
        }
        page.table({"run", "quantity", "n", "mean", "sd", "10 %", "median", "90 %", "max"}, rows,
                   "Hop statistics. A hop runs from one bed contact (or pick-up) to the next; its "
                   "height is the peak "
                   "of the particle's bottom above the crests, its length the streamwise distance.",
                   {false, false, true, true, true, true, true, true, true}, cls);
        page.figure("fig-hops", svg("hops_histograms"),
                    "Distributions of hop height, length and duration, and of the number of hops "
                    "between a pick-up "
                    "and a stop, for both runs (densities)." +
                        unusable_note() + files("hops_histograms"));
    }

    // 6. Findings.
    page.section("findings", "The paper's findings, tested");
    page.para(
        fmt::format("Spec 1.8 lists what the paper reports from its figs. 7–8. Each is tested here "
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
                   "The paper's findings (spec 1.8) against the runs. Probabilities are fractions "
                   "of the time spent in a layer; velocities are in u*.");
    }

    // 7. Published comparisons.
    page.section("comparisons", "Published comparisons");
    {
        std::vector<std::vector<std::string>> rows;
        const RunData* ref = G ? G : S;
        if (ref && ref->scene) {
            const Scene& sc = *ref->scene;
            const double s = sc.sediment.specific_gravity, d = sc.sediment.diameter;
            const double usc = critical_u_star(0.05, s, d);
            if (G) {
                const double q = G->stat("transport_rate_m2_s"), qb = G->run("mpm_rate_m2_s");
                const Estimate qe = block_mean(G->block_transport);
                const double upre = RunData::get(G->prerun_attr, "mean_u_m_s");
                rows.push_back(
                    {"transport rate <i>q</i> (group) <b>— a consistency check</b>",
                     fmt::format("Meyer-Peter &amp; Müller (1948): <i>q</i><sub>B</sub> = "
                                 "8(τ<sub>*</sub> − 0.047)<sup>3/2</sup>"
                                 "√((s−1)gd³), τ<sub>*</sub> = {:g}",
                                 G->run("tau_star")),
                     plus_minus(q, qe.se) + " m²/s", num(qb, 5) + " m²/s", fixed(q / qb, 4),
                     fmt::format("N is set from MPM and the pre-run velocity, so q/q<sub>B</sub> = "
                                 "ū<sub>group</sub>/ū<sub>pre</sub> = {:.4f}/{:.4f} = {:.4f}: the "
                                 "ratio only shows "
                                 "how collisions change the mean velocity.",
                                 G->stat("mean_u_m_s"), upre, G->stat("mean_u_m_s") / upre)});
            }
            auto flvb_row = [&](const RunData& r, double ustar, const std::string& which) {
                const double up = fernandez_luque_van_beek(ustar, usc);
                const double u = r.stat("mean_u_m_s");
                rows.push_back({fmt::format("mean particle velocity ū ({})", which),
                                fmt::format("Fernandez Luque &amp; van Beek (1976): "
                                            "<i>u</i><sub>p</sub> = 11.5(<i>u</i><sub>*</sub> − "
                                            "0.7<i>u</i><sub>*c</sub>), τ<sub>*c</sub> = 0.05, "
                                            "u<sub>*c</sub> = {:.4f} m/s, "
                                            "u<sub>*</sub> = {:.4f} m/s",
                                            usc, ustar),
                                plus_minus(u, r.stat("mean_u_stderr_m_s")) + " m/s",
                                fmt::format("{:.4f} m/s", up), fixed(u / up, 3), ""});
            };
            if (S) flvb_row(*S, S->scene->flow.u_star, "single particle");
            if (G) flvb_row(*G, G->scene->flow.u_star, "group");
            const Derived dv = derive(sc);
            if (G && dv.u_star_from_depth_slope) {
                const double up = fernandez_luque_van_beek(*dv.u_star_from_depth_slope, usc);
                rows.push_back(
                    {"mean particle velocity ū (group), with u* = √(ghI<sub>e</sub>)",
                     fmt::format("the same formula with the table's other friction velocity, "
                                 "u<sub>*</sub> = "
                                 "{:.4f} m/s",
                                 *dv.u_star_from_depth_slope),
                     plus_minus(G->stat("mean_u_m_s"), G->stat("mean_u_stderr_m_s")) + " m/s",
                     fmt::format("{:.4f} m/s", up), fixed(G->stat("mean_u_m_s") / up, 3),
                     "table 1 is not self-consistent (spec 1.7); the run's flow uses u* = "
                     "11.6 cm/s"});
            }
        }
        page.table({"quantity", "published formula", "this run", "published", "ratio", "note"},
                   rows, "Measured quantities against published formulas (cited in § references).");
        page.figure("fig-comparisons", svg("published_comparisons"),
                    "(a) The group run's transport rate on the Meyer-Peter &amp; Müller curve (by "
                    "construction, "
                    "since N follows from it). (b) Mean particle velocities against the Fernandez "
                    "Luque &amp; van "
                    "Beek relation (the two points sit at the same u*, drawn ±0.004 m/s apart to "
                    "be told apart). Error bars: ±1 "
                    "block standard error." +
                        unusable_note() + files("published_comparisons"));
    }

    // 8. Sensitivity.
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
        page.figure("fig-sens-pdf", svg("sensitivity_existence_pdf"),
                    "Existence probability density of the group run for each varied assumption "
                    "(black: baseline)." +
                        files("sensitivity_existence_pdf"));
        page.figure("fig-sens-u", svg("sensitivity_velocity"),
                    "Mean particle velocity u/u* of the group run for each varied assumption "
                    "(black: baseline), drawn where p ≥ 0.005." +
                        files("sensitivity_velocity"));
        std::vector<std::vector<std::string>> rows;
        std::vector<std::string> cls;
        auto add = [&](const RunData& r, const std::string& key, const std::string& value) {
            if (!r.usable()) {
                rows.push_back({key, value, "<b>left out</b>", "—", "—", "—", "—", "—", "—",
                                esc(r.problem())});
                cls.push_back("bad");
                return;
            }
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
            rows.push_back({key, value, fmt::format("{:.0f}", r.run("N")),
                            plus_minus(r.stat("mean_u_m_s") / us, r.stat("mean_u_stderr_m_s") / us),
                            fixed(r.stat("mean_hop_height_over_d"), 2),
                            fixed(r.stat("mean_hop_length_over_d"), 1),
                            fixed(r.stat("transport_rate_m2_s") / r.run("mpm_rate_m2_s"), 3),
                            fixed(near, 3), fixed(mid, 3),
                            fmt::format("{} of {}{}", rep, fs.size(),
                                        which.empty() ? "" : " (" + which + ")")});
            cls.push_back("");
        };
        if (sweep_base) add(*sweep_base, "baseline", "—");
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

    // 9. Checks.
    page.section("checks", "Checks");
    page.para(
        fmt::format("Each check states its tolerance. {} of {} pass{}.",
                    result.checks - result.checks_failed, result.checks,
                    result.checks_failed
                        ? fmt::format("; <span class=\"fail\">{} fail</span>", result.checks_failed)
                        : ""));
    {
        std::vector<std::vector<std::string>> rows;
        std::vector<std::string> cls;
        for (const auto& c : checks) {
            rows.push_back({esc(c.source), esc(c.name), esc(c.check), esc(c.value),
                            esc(c.tolerance), pass_html(c.pass), esc(c.note)});
            cls.push_back(c.pass ? "" : "bad");
        }
        page.table({"source", "case", "check", "value", "tolerance", "result", "note"}, rows,
                   "Conservation, overlap, NaN, convergence and determinism from the run files; "
                   "the sweep runs; "
                   "and the hard-case suite when given.",
                   {}, cls);
    }
    page.figure("fig-convergence", svg("convergence_blocks"),
                "The statistics block by block: (a) each block's mean particle velocity, (b) the "
                "group's transport "
                "rate per block over the MPM rate. The convergence check compares successive "
                "cumulative blocks." +
                    unusable_note() + files("convergence_blocks"));
    if (!hard)
        page.html(
            "<p class=\"absent\">No hard-case results given (<code>--checks JSON</code>): the hard "
            "cases of "
            "spec 3 are not in this table.</p>\n");

    // 10. Effects and cost.
    page.section("effects", "Effects and the cost of each stage");
    {
        const auto es = effects_of(single), eg = effects_of(group);
        std::vector<EffectCost> costs;
        if (bench) costs = effect_costs(*bench);
        std::vector<std::vector<std::string>> rows;
        for (const auto& e : all_effects()) {
            std::string cost = bench ? "<span class=\"absent\">no on/off pair</span>" : "";
            for (const auto& c : costs)
                if (c.effect == e && std::isfinite(c.with_ns) && std::isfinite(c.without_ns)) {
                    cost = fmt::format(
                        "{:+.2f} ns ({:+.1f} %) at N = {} [{}]", c.with_ns - c.without_ns,
                        100.0 * (c.with_ns - c.without_ns) / c.without_ns, c.n, esc(c.family));
                    break;
                }
            rows.push_back(
                {"<code>" + e + "</code>", tick(es.count(e) > 0), tick(eg.count(e) > 0), cost});
        }
        page.table(
            {"effect", "single", "group", bench ? "cost per particle-step (benchmark on/off)" : ""},
            rows,
            "Which effects each run ran (from the run files). A disabled effect costs nothing in "
            "the inner "
            "loop: the kernels are specialised per effect set.");
        if (!bench)
            page.html(
                "<p class=\"absent\">No benchmark given (<code>--bench JSON</code>): forces "
                "evaluated together "
                "are costed by the benchmark's on/off ratios, which are not in this report.</p>\n");
        struct Stage {
            const char* key;
            const char* name;
            bool per_step;
        };
        const Stage stages[] = {{"prerun_s", "single-particle pre-run", false},
                                {"forces_integration_s", "forces and integration", true},
                                {"bed_contacts_s", "bed contacts", true},
                                {"pair_contacts_s", "pair contacts", true},
                                {"statistics_s", "statistics", true},
                                {"output_s", "output", true},
                                {"wall_s", "total (wall)", true}};
        std::vector<std::vector<std::string>> trows;
        std::vector<std::string> tcls;
        for (const Stage& st : stages) {
            std::vector<std::string> row = {st.name};
            for (const RunData* r : {&single, &group}) {
                const double t = r->time(st.key), wall = r->time("wall_s");
                const double ps = r->run("steps") * r->run("N");
                row.push_back(std::isfinite(t) ? fmt::format("{:.4f}", t) : "—");
                row.push_back(
                    std::isfinite(t) && wall > 0 ? fmt::format("{:.1f} %", 100.0 * t / wall) : "—");
                row.push_back(st.per_step && std::isfinite(t) && ps > 0
                                  ? fmt::format("{:.1f}", t / ps * 1e9)
                                  : "—");
            }
            trows.push_back(row);
            tcls.push_back("");
        }
        page.table({"stage", "single [s]", "share", "ns / particle-step", "group [s]", "share",
                    "ns / particle-step"},
                   trows,
                   "Wall time of each stage, from /timing of the run files (the only part allowed "
                   "to differ "
                   "between two runs of the same scene and seed).",
                   {false, true, true, true, true, true, true}, tcls);
        if (!costs.empty()) {
            std::vector<std::vector<std::string>> crow;
            for (const auto& c : costs)
                crow.push_back({"<code>" + c.effect + "</code>", esc(c.family), std::to_string(c.n),
                                fixed(c.with_ns, 2), fixed(c.without_ns, 2),
                                fmt::format("{:.3f}", c.with_ns / c.without_ns)});
            page.table({"effect", "benchmark", "N", "with [ns]", "without [ns]", "ratio"}, crow,
                       "Each effect's cost from the benchmark: time per particle-step with all "
                       "effects and with the "
                       "one effect off, measured side by side in one run.",
                       {false, false, true, true, true, true});
        }
    }

    // 11. Accuracy against cost.
    page.section("accuracy", "Accuracy against cost");
    if (study) {
        page.figure(
            "fig-pareto", svg("accuracy_vs_cost"),
            fmt::format(
                "Error against wall time per simulated second for each integrator, time step and "
                "contact timing of the study in <code>{}</code>; grey: the Pareto front; open "
                "circle: "
                "the paper's setting (RK4, Δt = 0.002 s, straight-line contacts).{}",
                esc(study->dir.string()), files("accuracy_vs_cost")));
        std::vector<std::vector<std::string>> rows;
        for (const auto& r : study->rows) {
            std::string m;
            for (const auto& name : study->metrics) {
                auto it = r.metrics.find(name);
                if (it != r.metrics.end())
                    m += fmt::format("{}: {:.3g}<br>", esc(name), it->second);
            }
            rows.push_back({esc(r.integrator), fmt::format("{:g}", r.dt), esc(r.contact_timing),
                            fmt::format("{:.4g}", r.wall_s_per_sim_s),
                            m + (r.paper() ? "<b>the paper's setting</b>" : "")});
        }
        page.table({"integrator", "Δt [s]", "contact timing", "wall s / simulated s", "errors"},
                   rows, "The accuracy study's points (accuracy.json).",
                   {false, true, false, true, false});
    } else {
        page.html(
            "<p class=\"absent\">Not given (<code>--study DIR</code> with accuracy.json and "
            "accuracy.csv, "
            "written by <code>bedload study accuracy</code>): no accuracy-against-cost "
            "figure.</p>\n");
    }

    // 12. Cost against N.
    page.section("cost", "Cost against the number of particles");
    if (bench) {
        auto ctx = [&](const char* key) {
            auto it = bench->context.find(key);
            return it == bench->context.end() ? std::string() : it->second;
        };
        std::string machine = ctx("cpu_model");
        if (!ctx("cores").empty())
            machine += cat(machine.empty() ? "" : ", ", ctx("cores")) + " cores";
        else if (bench->cpus > 0)
            machine += fmt::format("{}{} CPUs", machine.empty() ? "" : ", ", bench->cpus);
        if (!ctx("bedload_arch").empty()) machine += cat(", build ", ctx("bedload_arch"));
        if (!ctx("dt_s").empty()) machine += cat(", Δt = ", ctx("dt_s")) + " s";
        page.figure(
            "fig-cost", svg("cost_vs_n"),
            fmt::format("Wall time per particle-step against N, from Google Benchmark ({}{}{}). "
                        "One line per family measured at two or more N; the dashed line is the "
                        "bare RK4 kernel (no contacts) measured in the same run.{}",
                        esc(bench->file.string()),
                        bench->date.empty() ? "" : cat(", ", esc(bench->date)),
                        machine.empty() ? "" : cat("; ", esc(machine)), files("cost_vs_n")));
        // The issue's targets, each a ratio to a baseline measured in the same run.
        {
            std::vector<std::vector<std::string>> trows;
            for (const BenchTarget& t : bench_targets(*bench))
                trows.push_back(
                    {t.quantity, t.measured, t.target,
                     t.pass ? pass_html(*t.pass)
                            : std::string(t.measured == "not measured"
                                              ? "<span class=\"absent\">not measured</span>"
                                              : "—"),
                     t.compared + (t.compared.empty() || t.note.empty() ? "" : "<br>") + t.note});
            page.table({"quantity", "measured", "target", "verdict", "from"}, trows,
                       "The performance targets as measured ratios: each is quoted against a "
                       "baseline measured in the same run (the machine is noisy), except the "
                       "LAMMPS anchor, which is quoted from the issue.",
                       {false, true, false, false, false});
        }
        if (!bench->skipped.empty()) {
            std::vector<std::vector<std::string>> srows;
            for (const auto& [name, message] : bench->skipped)
                srows.push_back({cat("<code>", esc(name)) + "</code>", esc(message)});
            page.table({"benchmark", "why it has no result"}, srows,
                       "Benchmarks of the run that were skipped.");
        }
        std::vector<std::vector<std::string>> rows;
        // Ratios against a baseline family measured in the same run (the bare kernel when present).
        std::string base_family;
        for (const auto& r : bench->rows)
            if (r.family.find("bare") != std::string::npos) {
                base_family = r.family;
                break;
            }
        for (const auto& r : bench->rows) {
            // Ratios/ rows time several things per iteration: their figures are counters.
            const bool ratios_row = r.base.rfind("Ratios/", 0) == 0;
            double ratio = kNaN;
            if (!base_family.empty() && !ratios_row)
                for (const auto& b : bench->rows)
                    if (b.family == base_family && b.n == r.n)
                        ratio = r.ns_per_item() / b.ns_per_item();
            rows.push_back(
                {cat("<code>", esc(r.name)) + "</code>", r.n > 0 ? std::to_string(r.n) : "—",
                 fmt::format("{:.4g}", r.real_time_s * 1e3),
                 ratios_row ? "—" : fixed(r.ns_per_item(), 2),
                 std::isfinite(r.items_per_second) ? fmt::format("{:.3g}", r.items_per_second / 1e6)
                                                   : "—",
                 std::isfinite(ratio) ? fmt::format("{:.2f}", ratio) : "—"});
        }
        page.table({"benchmark", "N", "time [ms]", "ns / particle-step", "M items/s",
                    base_family.empty() ? "ratio" : cat("ratio to ", esc(base_family))},
                   rows, "Every benchmark of the run.", {false, true, true, true, true, true});
    } else {
        page.html(
            "<p class=\"absent\">Not given (<code>--bench JSON</code>, written by <code>make "
            "bench</code>): no "
            "cost-against-N figure.</p>\n");
    }

    // 13. Figure files.
    page.section("files", "Figure files");
    {
        std::vector<std::vector<std::string>> rows;
        for (const auto& f : figs.figures()) rows.push_back({esc(f.title), files(f.name)});
        page.table(
            {"figure", "files"}, rows,
            "Every figure as SVG, PDF and PNG beside its gnuplot script and data, under figures/. "
            "Restyle the "
            "script and run <code>gnuplot NAME.gp</code> in that directory to redraw all three.");
    }

    // 14. References.
    page.section("references", "References");
    page.html(
        "<ol class=\"refs\">"
        "<li>Gotoh, H., Tsujimoto, T. &amp; Nakagawa, H. Numerical analysis of the dynamics of "
        "bed-load particles "
        "as granular material. Proc. Japan Society of Civil "
        "Engineers (JSCE), early 1990s.</li>"
        "<li>Meyer-Peter, E. &amp; Müller, R. (1948). Formulas for bed-load transport. Proc. 2nd "
        "Meeting of the "
        "International Association for Hydraulic Structures Research (IAHR), Stockholm, 39–64.</li>"
        "<li>Fernandez Luque, R. &amp; van Beek, R. (1976). Erosion and transport of bed-load "
        "sediment. Journal of "
        "Hydraulic Research 14(2), 127–144.</li>"
        "<li>Tsujimoto, T. &amp; Nakagawa, H. The irregular successive saltation model, ref. 1 of "
        "the paper: the "
        "source of its single-particle model and stop criterion.</li>"
        "<li>Campbell, C. S. &amp; Brennen, C. E. (1985). Computer simulation of granular shear "
        "flows. Journal of "
        "Fluid Mechanics 151, 167–188.</li>"
        "</ol>\n");

    const std::string doc = page.document("bedload validation report", header);
    progress(0.75);

    // ---- Write, print, and only then put the page under its final name.
    const fs::path html_part = out / "index.part.html";
    write_text(html_part, doc);
    result.html = (out / "index.html").string();
    if (o.pdf) {
        if (chromium.empty())
            throw InputError(
                "chromium is not installed (Debian package chromium; run scripts/install-deps)");
        const fs::path pdf_part = out / ".work" / "report.pdf";
        const fs::path profile = out / ".work" / "chromium-profile";
        auto args = chromium_args(chromium, profile);
        args.insert(args.begin(), {"timeout", "300"});
        args.push_back("--no-pdf-header-footer");
        args.push_back("--print-to-pdf=" + fs::absolute(pdf_part).string());
        args.push_back("file://" + fs::absolute(html_part).string());
        const fs::path log = out / ".work" / "chromium.log";
        const int st = run_process(args, {}, log);
        bool ok = st == 0 && fs::exists(pdf_part) && fs::file_size(pdf_part) > 1000;
        if (ok) {
            std::ifstream in(pdf_part, std::ios::binary);
            char magic[5] = {};
            in.read(magic, 4);
            ok = std::string(magic) == "%PDF";
        }
        if (!ok)
            throw InputError(fmt::format("chromium could not print the PDF (exit {}; see {})", st,
                                         log.string()));
        fs::rename(pdf_part, out / "report.pdf");
        result.pdf = (out / "report.pdf").string();
    }
    progress(0.95);

    // A summary for CI: the nightly job gates on the failed checks.
    {
        json s;
        s["report"] = "index.html";
        s["generated"] = now;
        s["code_version"] = BEDLOAD_VERSION;
        s["findings"] = json::array();
        for (const auto& f : findings)
            s["findings"].push_back(
                {{"id", f.id}, {"verdict", to_string(f.verdict)}, {"reason", f.reason}});
        s["findings_reproduced"] = result.findings_reproduced;
        s["checks"] = result.checks;
        s["checks_failed"] = result.checks_failed;
        s["failed"] = json::array();
        std::string failed_txt;
        for (const auto& c : result.failed) {
            s["failed"].push_back({{"source", c.source},
                                   {"case", c.name},
                                   {"check", c.check},
                                   {"value", c.value},
                                   {"tolerance", c.tolerance}});
            failed_txt += fmt::format("{} | {} | {} | {} (tolerance {})\n", c.source, c.name,
                                      c.check, c.value, c.tolerance);
        }
        s["unusable_runs"] = result.unusable_runs;
        write_text(out / "summary.json", s.dump(2) + "\n");
        write_text(out / "failed-checks.txt", failed_txt);
    }
    fs::remove_all(out / ".work", ec);
    fs::rename(html_part, out / "index.html");
    progress(1.0);
    return result;
}

}  // namespace bedload::report

#include "app/study.hpp"

#include <fmt/format.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "app/json_file.hpp"
#include "app/strict_yaml.hpp"
#include "core/physics.hpp"
#include "engine/rng.hpp"
#include "engine/simulation.hpp"

namespace bedload::app {

namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kIntegrators = {"euler", "heun", "rk4", "rk45", "exponential"};
const std::vector<std::string> kTimings = {"paper", "ordered", "dense"};

IntegratorKind integrator_of(const std::string& w) {
    for (auto k : {IntegratorKind::euler, IntegratorKind::heun, IntegratorKind::rk4,
                   IntegratorKind::rk45, IntegratorKind::exponential})
        if (to_string(k) == w) return k;
    throw InputError("unknown integrator " + w);
}
CollisionTiming timing_of(const std::string& w) {
    for (auto k : {CollisionTiming::paper, CollisionTiming::ordered, CollisionTiming::dense})
        if (to_string(k) == w) return k;
    throw InputError("unknown contact timing " + w);
}

std::string read_text(const std::string& path, const char* what) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(fmt::format("{}: cannot open the {}", path, what));
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

using Clock = std::chrono::steady_clock;
double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::string setting(IntegratorKind k, double dt, CollisionTiming c) {
    return fmt::format("{}/{:g}/{}", to_string(k), dt, to_string(c));
}

}  // namespace

StudyConfig load_study_text(const std::string& text, const std::string& origin,
                            const std::string& base_dir,
                            const std::vector<std::string>& overrides) {
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
        throw InputError(
            fmt::format("{}:{}: YAML syntax error: {}", origin, e.mark.line + 1, e.msg));
    }
    reject_duplicate_keys(root, origin);
    if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    apply_overrides(root, overrides);
    StrictMap top(root, "", origin);
    StudyConfig c;
    c.name = top.text("study", c.name);
    const std::string scene = top.text("scene", "");
    if (scene.empty()) top.fail_at(root, "scene", "is required (the base scene's YAML file)");
    c.scene_path = fs::path(scene).is_absolute() ? scene : (fs::path(base_dir) / scene).string();
    c.scene_set = top.strings("set", {});
    {
        StrictMap s = top.child("sweep");
        for (const auto& w : s.words("integrators", {"euler", "heun", "rk4", "rk45"}, kIntegrators))
            c.integrators.push_back(integrator_of(w));
        c.dts = s.numbers("dt", {0.004, 0.002, 0.001}, 0.0, 0.1, true);
        for (const auto& w : s.words("contact_timing", {"paper", "ordered"}, kTimings))
            c.timings.push_back(timing_of(w));
        s.finish();
    }
    {
        StrictMap s = top.child("reference");
        c.reference.integrator =
            integrator_of(s.word("integrator", to_string(c.reference.integrator), kIntegrators));
        c.reference.dt = s.number("dt", c.reference.dt, 0.0, 0.1, true);
        c.reference.timing =
            timing_of(s.word("contact_timing", to_string(c.reference.timing), kTimings));
        c.reference.rtol = s.number("rtol", c.reference.rtol, 0.0, 1.0, true);
        c.reference.atol = s.number("atol", c.reference.atol, 0.0, 1.0, true);
        s.finish();
    }
    {
        StrictMap s = top.child("hops");
        c.hops.count = int(s.integer("count", c.hops.count, 1, 10000));
        c.hops.alpha_sequence_deg =
            s.numbers("alpha_sequence_deg", c.hops.alpha_sequence_deg, -90.0, 90.0, true);
        s.finish();
    }
    {
        StrictMap s = top.child("statistics");
        c.statistics.seeds = int(s.integer("seeds", c.statistics.seeds, 2, 100000));
        c.statistics.t_end = s.number("t_end", c.statistics.t_end, 0.0, 1e7, true);
        c.statistics.spin_up = s.number("spin_up", c.statistics.spin_up, 0.0, 1e7);
        c.statistics.bootstrap = int(s.integer("bootstrap", c.statistics.bootstrap, 10, 1000000));
        if (c.statistics.spin_up >= c.statistics.t_end)
            s.fail_at(s.raw("spin_up"), "spin_up", "must be shorter than 'statistics.t_end'");
        s.finish();
    }
    {
        StrictMap s = top.child("timing");
        c.timing.repeats = int(s.integer("repeats", c.timing.repeats, 1, 1000));
        c.timing.t_end = s.number("t_end", c.timing.t_end, 0.0, 1e6, true);
        s.finish();
    }
    c.threads = int(top.integer("threads", c.threads, 1, 256));
    top.finish();
    for (double dt : c.dts)
        if (c.reference.dt > dt)
            throw InputError(
                fmt::format("{}: 'reference.dt' = {} must not exceed the sweep's smallest dt ({})",
                            origin, c.reference.dt, dt));
    return c;
}

StudyConfig load_study_file(const std::string& path, const std::vector<std::string>& overrides) {
    const std::string text = read_text(path, "study file");
    return load_study_text(text, path, fs::path(path).parent_path().string(), overrides);
}

double student_t_975(double dof) {
    // Two-sided 95 % quantiles of Student's t; between table entries, linear in 1/dof.
    static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                   2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                   2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                   2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
    if (!(dof >= 1.0)) return table[0];
    if (dof <= 30.0) {
        const int lo = int(std::floor(dof));
        if (lo >= 30) return table[29];
        const double a = table[lo - 1], b = table[lo];
        const double w = (1.0 / lo - 1.0 / dof) / (1.0 / lo - 1.0 / (lo + 1));
        return a + (b - a) * w;
    }
    const double z = 1.959964;  // dof -> infinity
    return z + (table[29] - z) * (30.0 / dof);
}

double fitted_order(const std::vector<double>& dt, const std::vector<double>& err) {
    const std::size_t n = dt.size();
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double x = std::log(dt[i]), y = std::log(err[i]);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    const double den = double(n) * sxx - sx * sx;
    return den > 0 ? (double(n) * sxy - sx * sy) / den : std::nan("");
}

double hermite_apex(double y0, double v0, double y1, double v1, double dt) {
    // y(s) = A s^3 + B s^2 + C s + y0 on s in [0, 1].
    const double C = dt * v0;
    const double B = 3.0 * (y1 - y0) - 2.0 * dt * v0 - dt * v1;
    const double A = 2.0 * (y0 - y1) + dt * v0 + dt * v1;
    auto at = [&](double s) { return ((A * s + B) * s + C) * s + y0; };
    double best = std::max(y0, y1);
    // y'(s) = 3A s^2 + 2B s + C = 0.
    const double a = 3.0 * A, b = 2.0 * B;
    if (std::abs(a) < 1e-300) {
        if (b != 0.0) {
            const double s = -C / b;
            if (s > 0 && s < 1) best = std::max(best, at(s));
        }
        return best;
    }
    const double disc = b * b - 4.0 * a * C;
    if (disc < 0) return best;
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    for (double s : {q / a, q != 0.0 ? C / q : -1.0})
        if (s > 0 && s < 1) best = std::max(best, at(s));
    return best;
}

HopRecord run_hops(const Scene& sc, int count) {
    const double d = sc.sediment.diameter, dt = sc.numerics.dt;
    Engine e(sc, StreamDomain::particle, 1, 0.0);
    auto& s = e.state();
    s.resting[0] = 1;  // a pick-up at x = 0, as in a single run
    s.y[0] = 0.5 * d;
    HopRecord rec;
    double x0 = 0.0, peak = 0.5 * d;
    const double t_cap = 20.0 * count + 10.0;
    const auto max_steps = std::uint64_t(std::llround(t_cap / dt));
    for (std::uint64_t step = 0; step < max_steps; ++step) {
        const double y_prev = s.y[0], v_prev = s.v[0];
        const bool was_resting = s.resting[0] != 0;
        e.step(step, true);
        const auto& events = e.step_events();
        for (const Event& ev : events) {
            if (ev.kind == EventKind::relaunch) {
                x0 = ev.x;
                peak = ev.y;
            } else if (ev.kind == EventKind::stop) {
                ++rec.stops;
            } else if (ev.kind == EventKind::bed_impact) {
                rec.contact_x_d.push_back(ev.x / d);
                rec.length_d.push_back((ev.x - x0) / d);
                rec.height_d.push_back((std::max(peak, ev.y) - 0.5 * d) / d);
                if (int(rec.contact_x_d.size()) == count) return rec;
                x0 = ev.x;
                peak = ev.y;
            }
        }
        // The apex lies between two samples: refine it on the step's cubic Hermite so the
        // metric measures the integration, not the sampling of the statistics.
        if (events.empty() && !was_resting && !s.resting[0] && v_prev > 0 && s.v[0] <= 0)
            peak = std::max(peak, hermite_apex(y_prev, v_prev, s.y[0], s.v[0], dt));
        peak = std::max(peak, s.y[0]);
    }
    throw std::runtime_error(fmt::format("the hop run reached only {} of {} bed contacts in {} s",
                                         rec.contact_x_d.size(), count, t_cap));
}

namespace {

struct Point {
    IntegratorKind integrator;
    double dt;
    CollisionTiming timing;
    Scene stats_scene, hop_scene;
    bool stats = true;  // false for the reference self-check (hops only)
    std::optional<HopRecord> hops;
    std::vector<SeedStatistics> seeds;
    std::optional<std::string> failure;
    std::mutex mutex;
};

Scene with_numerics(const Scene& base, IntegratorKind k, double dt, CollisionTiming c,
                    const std::vector<std::string>& extra, const std::string& origin) {
    std::vector<std::string> set{"numerics.integrator=" + to_string(k),
                                 fmt::format("numerics.dt={}", dt),
                                 "numerics.collision_timing=" + to_string(c)};
    set.insert(set.end(), extra.begin(), extra.end());
    return load_scene_text(emit_scene(base), origin, set);
}

// The statistics of one seed; the scene's run.seed and initial states are set by the caller.
SeedStatistics run_seed(const Scene& sc, double t_end, double spin_up, double* wall, double* cpu) {
    const std::size_t n = sc.mode == Mode::group ? std::size_t(*sc.particles.count) : 1;
    Engine e(sc, StreamDomain::particle, n, sc.domain.length.value_or(0.0));
    start_particles(sc, nullptr, e);  // the caller's states, or a single pick-up
    const double dt = sc.numerics.dt;
    const auto total = std::uint64_t(std::llround(t_end / dt));
    const auto spin = std::uint64_t(std::llround(spin_up / dt));
    const auto w0 = Clock::now();
    const double c0 = cpu_seconds();
    for (std::uint64_t step = 0; step < total; ++step) e.step(step, step >= spin);
    if (cpu) *cpu = cpu_seconds() - c0;
    if (wall) *wall = std::chrono::duration<double>(Clock::now() - w0).count();
    if (e.nan_count() > 0) throw std::runtime_error("the run produced NaN or Inf");
    SeedStatistics out;
    if (spin < total) {
        e.statistics().end_block();
        const Summary sum = e.statistics().cumulative();
        out.pdf = sum.existence_pdf;
        out.mean_u = sum.mean_u;
        out.simulated = sum.duration;
    }
    return out;
}

struct EnsembleMoments {
    std::vector<double> mean_pdf, var_pdf;
    double mean_u = 0, var_u = 0;
    std::size_t m = 0;
};
EnsembleMoments moments(const std::vector<SeedStatistics>& seeds) {
    EnsembleMoments out;
    out.m = seeds.size();
    const std::size_t bins = seeds.front().pdf.size();
    out.mean_pdf.assign(bins, 0.0);
    out.var_pdf.assign(bins, 0.0);
    for (const auto& s : seeds) {
        for (std::size_t k = 0; k < bins; ++k) out.mean_pdf[k] += s.pdf[k] / double(out.m);
        out.mean_u += s.mean_u / double(out.m);
    }
    for (const auto& s : seeds) {
        for (std::size_t k = 0; k < bins; ++k)
            out.var_pdf[k] += std::pow(s.pdf[k] - out.mean_pdf[k], 2) / double(out.m - 1);
        out.var_u += std::pow(s.mean_u - out.mean_u, 2) / double(out.m - 1);
    }
    return out;
}

double l1(const std::vector<double>& a, const std::vector<double>& b, double bin_width) {
    double sum = 0;
    for (std::size_t k = 0; k < a.size(); ++k) sum += std::abs(a[k] - b[k]) * bin_width;
    return sum;
}

double percentile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    const double pos = q * double(v.size() - 1);
    const auto lo = std::size_t(std::floor(pos));
    const std::size_t hi = std::min(v.size() - 1, lo + 1);
    return v[lo] + (v[hi] - v[lo]) * (pos - double(lo));
}

// Compares an ensemble with the reference's: L1 of p(y/d) and the mean velocity.
void compare_statistics(StudyRow& row, const std::vector<SeedStatistics>& pt,
                        const std::vector<SeedStatistics>& ref, double bin_width, int bootstrap,
                        std::uint64_t key) {
    const EnsembleMoments a = moments(pt), r = moments(ref);
    row.pdf_l1 = l1(a.mean_pdf, r.mean_pdf, bin_width);
    // The L1 distance two ensembles of these sizes show from noise alone: E|N(0, s^2)| per bin.
    double floor = 0;
    for (std::size_t k = 0; k < a.mean_pdf.size(); ++k)
        floor += std::sqrt(2.0 / kPi * (a.var_pdf[k] / double(a.m) + r.var_pdf[k] / double(r.m))) *
                 bin_width;
    row.pdf_noise_floor = floor;
    // Percentile bootstrap over seeds, both ensembles resampled; deterministic draws.
    std::vector<double> samples;
    std::vector<double> pa(a.mean_pdf.size()), pr(a.mean_pdf.size());
    std::uint64_t draw = 0;
    for (int b = 0; b < bootstrap; ++b) {
        std::fill(pa.begin(), pa.end(), 0.0);
        std::fill(pr.begin(), pr.end(), 0.0);
        for (std::size_t i = 0; i < a.m; ++i) {
            const auto& s = pt[std::min(
                a.m - 1,
                std::size_t(random_at(key, StreamDomain::placement, 1, draw++) * double(a.m)))];
            for (std::size_t k = 0; k < pa.size(); ++k) pa[k] += s.pdf[k] / double(a.m);
        }
        for (std::size_t i = 0; i < r.m; ++i) {
            const auto& s = ref[std::min(
                r.m - 1,
                std::size_t(random_at(key, StreamDomain::placement, 2, draw++) * double(r.m)))];
            for (std::size_t k = 0; k < pr.size(); ++k) pr[k] += s.pdf[k] / double(r.m);
        }
        samples.push_back(l1(pa, pr, bin_width));
    }
    // The basic (reverse-percentile) interval: the noise biases L1 upward, and the
    // resampled L1 are biased once more, so reflecting them corrects the bias.
    row.pdf_l1_lo = std::max(0.0, 2.0 * row.pdf_l1 - percentile(samples, 0.975));
    row.pdf_l1_hi = std::max(0.0, 2.0 * row.pdf_l1 - percentile(samples, 0.025));
    // Mean velocity: Welch interval of the relative difference.
    row.mean_u = a.mean_u;
    const double ratio = a.mean_u / r.mean_u;
    row.mean_u_rel_diff = ratio - 1.0;
    const double va = a.var_u / double(a.m) / (r.mean_u * r.mean_u);
    const double vr = ratio * ratio * r.var_u / double(r.m) / (r.mean_u * r.mean_u);
    const double se = std::sqrt(va + vr);
    const double dof = (va + vr) * (va + vr) /
                       std::max(1e-300, va * va / double(a.m - 1) + vr * vr / double(r.m - 1));
    const double half = student_t_975(dof) * se;
    const double lo = row.mean_u_rel_diff - half, hi = row.mean_u_rel_diff + half;
    row.mean_u_rel_err = std::abs(row.mean_u_rel_diff);
    row.mean_u_err_lo = (lo <= 0 && hi >= 0) ? 0.0 : std::min(std::abs(lo), std::abs(hi));
    row.mean_u_err_hi = std::max(std::abs(lo), std::abs(hi));
    row.within_1pct =
        row.mean_u_rel_err <= 0.01 && std::max(0.0, row.pdf_l1 - row.pdf_noise_floor) <= 0.01;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
    double m = 0;
    for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, std::abs(a[k] - b[k]));
    return m;
}

}  // namespace

StudyResult run_accuracy_study(const StudyConfig& cfg,
                               const std::function<void(double)>& progress) {
    const auto wall0 = Clock::now();
    StudyResult res;
    res.config = cfg;
    const Scene base = load_scene_file(cfg.scene_path, cfg.scene_set);
    res.base_scene = base.name;
    res.mode = to_string(base.mode);
    if (!base.effects.bed_rebound)
        throw InputError(
            fmt::format("{}: the study's hops need the effect 'bed_rebound'", cfg.scene_path));

    // The statistics scene with N and L fixed once, at the base scene's own settings.
    std::optional<Prerun> prerun;
    const Scene eff = resolve_scene(base, prerun);
    res.n = std::size_t(*eff.particles.count);
    res.length = eff.mode == Mode::group ? eff.domain.length : std::nullopt;
    std::vector<std::vector<InitialState>> initial(std::size_t(cfg.statistics.seeds));
    for (int k = 0; k < cfg.statistics.seeds; ++k) {
        if (eff.mode != Mode::group) continue;
        initial[std::size_t(k)] = eff.particles.initial.empty()
                                      ? place_group(eff, *prerun, eff.run.seed + std::uint64_t(k))
                                      : eff.particles.initial;
    }

    // The hop scene: one particle, flat contact level, the fixed sequence of angles.
    Scene hop = eff;
    hop.mode = Mode::single;
    hop.effects.particle_collisions = hop.effects.periodic_x = false;
    hop.particles.initial.clear();
    hop.particles.count = 1;
    hop.domain.length.reset();
    hop.bed.model = BedModel::sequence;
    hop.bed.alpha_sequence_deg = cfg.hops.alpha_sequence_deg;

    std::vector<std::unique_ptr<Point>> points;
    auto add_point = [&](IntegratorKind k, double dt, CollisionTiming c,
                         const std::vector<std::string>& extra, bool stats) {
        auto p = std::make_unique<Point>();
        p->integrator = k;
        p->dt = dt;
        p->timing = c;
        p->stats = stats;
        const std::string origin = "study point " + setting(k, dt, c);
        p->stats_scene = with_numerics(eff, k, dt, c, extra, origin);
        p->hop_scene = with_numerics(hop, k, dt, c, extra, origin + " (hops)");
        p->seeds.resize(std::size_t(cfg.statistics.seeds));
        points.push_back(std::move(p));
    };
    const std::vector<std::string> ref_tol{fmt::format("numerics.rtol={}", cfg.reference.rtol),
                                           fmt::format("numerics.atol={}", cfg.reference.atol)};
    add_point(cfg.reference.integrator, cfg.reference.dt, cfg.reference.timing, ref_tol, true);
    add_point(cfg.reference.integrator, 2.0 * cfg.reference.dt, cfg.reference.timing, ref_tol,
              false);
    for (auto k : cfg.integrators)
        for (double dt : cfg.dts)
            for (auto c : cfg.timings) add_point(k, dt, c, {}, true);

    // Jobs: each point's hop run and each of its seeds, most expensive first.
    struct Job {
        Point* point;
        int seed;  // -1: the hop run
        double cost;
    };
    std::vector<Job> jobs;
    for (auto& p : points) {
        const double per_step = p->integrator == IntegratorKind::rk45 ? 4.0 : 1.0;
        jobs.push_back({p.get(), -1, per_step * 0.2 / p->dt});
        if (p->stats)
            for (int k = 0; k < cfg.statistics.seeds; ++k)
                jobs.push_back(
                    {p.get(), k, per_step * double(res.n) * cfg.statistics.t_end / p->dt});
    }
    std::stable_sort(jobs.begin(), jobs.end(),
                     [](const Job& a, const Job& b) { return a.cost > b.cost; });
    const std::size_t timing_jobs = points.size() - 2;
    const double total_work = double(jobs.size() + timing_jobs);
    std::atomic<std::size_t> next{0}, done{0};
    std::mutex progress_mutex;
    auto tick = [&]() {
        const std::size_t n = ++done;
        if (progress) {
            std::lock_guard<std::mutex> lock(progress_mutex);
            progress(double(n) / total_work);
        }
    };
    auto worker = [&]() {
        for (std::size_t j; (j = next++) < jobs.size();) {
            const Job& job = jobs[j];
            Point& p = *job.point;
            try {
                if (job.seed < 0) {
                    p.hops = run_hops(p.hop_scene, cfg.hops.count);
                } else {
                    Scene sc = p.stats_scene;
                    sc.run.seed = eff.run.seed + std::uint64_t(job.seed);
                    if (sc.mode == Mode::group)
                        sc.particles.initial = initial[std::size_t(job.seed)];
                    p.seeds[std::size_t(job.seed)] = run_seed(
                        sc, cfg.statistics.t_end, cfg.statistics.spin_up, nullptr, nullptr);
                }
            } catch (const std::exception& e) {
                std::lock_guard<std::mutex> lock(p.mutex);
                if (!p.failure) p.failure = e.what();
            }
            tick();
        }
    };
    {
        std::vector<std::thread> pool;
        for (int t = 0; t < std::max(1, cfg.threads); ++t) pool.emplace_back(worker);
        for (auto& t : pool) t.join();
    }

    const Point& ref = *points[0];
    const Point& ref2 = *points[1];
    const std::string ref_name = setting(ref.integrator, ref.dt, ref.timing);
    if (ref.failure || ref2.failure)
        throw std::runtime_error(fmt::format("the reference {} failed: {}", ref_name,
                                             ref.failure ? *ref.failure : *ref2.failure));
    if (ref.hops->stops > 0)
        throw InputError(fmt::format(
            "the reference's hop run stopped on the bed ({} stops) before {} contacts; choose "
            "steeper angles in 'hops.alpha_sequence_deg' or fewer 'hops.count'",
            ref.hops->stops, cfg.hops.count));
    const double bw = eff.stats.bin_width_d;
    const std::size_t kk = std::size_t(cfg.hops.count) - 1;
    res.reference_mean_u = moments(ref.seeds).mean_u;
    res.reference_hop_position_err_d =
        std::abs(ref2.hops->contact_x_d[kk] - ref.hops->contact_x_d[kk]);
    res.reference_hop_length_err_d = max_abs_diff(ref2.hops->length_d, ref.hops->length_d);
    res.reference_hop_height_err_d = max_abs_diff(ref2.hops->height_d, ref.hops->height_d);
    {
        const EnsembleMoments r = moments(ref.seeds);
        double floor = 0;
        for (std::size_t k = 0; k < r.mean_pdf.size(); ++k)
            floor += std::sqrt(2.0 / kPi * 2.0 * r.var_pdf[k] / double(r.m)) * bw;
        res.reference_pdf_noise_floor = floor;
    }

    // Wall time per simulated second, best of several repeats, one point at a time.
    for (std::size_t i = 2; i < points.size(); ++i) {
        Point& p = *points[i];
        StudyRow row{p.integrator, p.dt, p.timing, false, std::nullopt};
        row.paper_setting = p.integrator == IntegratorKind::rk4 && std::abs(p.dt - 0.002) < 1e-12 &&
                            p.timing == CollisionTiming::paper;
        if (!p.failure) {
            try {
                Scene sc = p.stats_scene;
                if (sc.mode == Mode::group) sc.particles.initial = initial[0];
                double best_wall = 1e300, best_cpu = 1e300;
                for (int r = 0; r < cfg.timing.repeats; ++r) {
                    double wall = 0, cpu = 0;
                    run_seed(sc, cfg.timing.t_end, 0.0, &wall, &cpu);
                    best_wall = std::min(best_wall, wall);
                    best_cpu = std::min(best_cpu, cpu);
                }
                const double sim = double(std::llround(cfg.timing.t_end / p.dt)) * p.dt;
                row.wall_s_per_sim_s = best_wall / sim;
                row.cpu_s_per_sim_s = best_cpu / sim;
            } catch (const std::exception& e) {
                p.failure = e.what();
            }
        }
        tick();
        if (p.failure) {
            row.failure = *p.failure;
            res.rows.push_back(row);
            continue;
        }
        row.hop_position_err_d = std::abs(p.hops->contact_x_d[kk] - ref.hops->contact_x_d[kk]);
        row.hop_length_err_d = max_abs_diff(p.hops->length_d, ref.hops->length_d);
        row.hop_height_err_d = max_abs_diff(p.hops->height_d, ref.hops->height_d);
        compare_statistics(row, p.seeds, ref.seeds, bw, cfg.statistics.bootstrap,
                           0xACC0 + std::uint64_t(i));
        res.rows.push_back(row);
    }

    // Orders of convergence of the deterministic hop metrics, per series, above the
    // reference's own error (ten times it).
    const std::vector<std::pair<std::string, double StudyRow::*>> metrics{
        {"hop_position_err_d", &StudyRow::hop_position_err_d},
        {"hop_length_err_d", &StudyRow::hop_length_err_d},
        {"hop_height_err_d", &StudyRow::hop_height_err_d}};
    const std::map<std::string, double> floors{
        {"hop_position_err_d", res.reference_hop_position_err_d},
        {"hop_length_err_d", res.reference_hop_length_err_d},
        {"hop_height_err_d", res.reference_hop_height_err_d}};
    for (auto k : cfg.integrators)
        for (auto c : cfg.timings)
            for (const auto& [name, member] : metrics) {
                std::vector<double> dts, errs;
                for (const auto& row : res.rows) {
                    if (row.integrator != k || row.timing != c || row.failure) continue;
                    const double err = row.*member;
                    if (err > std::max(10.0 * floors.at(name), 1e-13)) {
                        dts.push_back(row.dt);
                        errs.push_back(err);
                    }
                }
                if (dts.size() >= 2)
                    res.orders.push_back({k, c, name, fitted_order(dts, errs), int(dts.size())});
            }
    res.wall_seconds = std::chrono::duration<double>(Clock::now() - wall0).count();
    return res;
}

namespace {

nlohmann::ordered_json row_json(const StudyRow& r, const StudyResult& res) {
    nlohmann::ordered_json j;
    j["integrator"] = to_string(r.integrator);
    j["dt"] = r.dt;
    j["contact_timing"] = to_string(r.timing);
    j["paper_setting"] = r.paper_setting;
    j["hop_position_err_d"] = r.hop_position_err_d;
    j["pdf_l1"] = r.pdf_l1;
    j["pdf_l1_ci"] = {r.pdf_l1_lo, r.pdf_l1_hi};
    j["mean_u_rel_err"] = r.mean_u_rel_err;
    j["mean_u_rel_err_ci"] = {r.mean_u_err_lo, r.mean_u_err_hi};
    j["hop_length_err_d"] = r.hop_length_err_d;
    j["hop_height_err_d"] = r.hop_height_err_d;
    j["pdf_noise_floor"] = r.pdf_noise_floor;
    j["mean_u_rel_diff"] = r.mean_u_rel_diff;
    j["mean_u_m_s"] = r.mean_u;
    j["within_1pct"] = r.within_1pct;
    j["wall_s_per_sim_s"] = r.wall_s_per_sim_s;
    j["cpu_s_per_sim_s"] = r.cpu_s_per_sim_s;
    j["seeds"] = res.config.statistics.seeds;
    j["sim_s_per_seed"] = res.config.statistics.t_end - res.config.statistics.spin_up;
    j["hops"] = res.config.hops.count;
    j["timing_repeats"] = res.config.timing.repeats;
    return j;
}

const StudyRow* find_row(const StudyResult& res, IntegratorKind k, double dt, CollisionTiming c) {
    for (const auto& r : res.rows)
        if (!r.failure && r.integrator == k && r.timing == c && std::abs(r.dt - dt) < 1e-12 * dt)
            return &r;
    return nullptr;
}

}  // namespace

std::string write_study(const StudyResult& res, const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec)
        throw InputError(
            fmt::format("{}: cannot create the output directory: {}", dir, ec.message()));
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (const auto& r : res.rows)
        if (!r.failure) rows.push_back(row_json(r, res));
    if (rows.empty()) throw std::runtime_error("every point of the study failed; nothing to write");

    std::ostringstream csv;
    csv << "integrator,dt,contact_timing,paper_setting,hop_position_err_d,pdf_l1,pdf_l1_ci_lo,"
           "pdf_l1_ci_hi,mean_u_rel_err,mean_u_rel_err_ci_lo,mean_u_rel_err_ci_hi,"
           "hop_length_err_d,hop_height_err_d,pdf_noise_floor,mean_u_rel_diff,mean_u_m_s,"
           "within_1pct,wall_s_per_sim_s,cpu_s_per_sim_s\n";
    for (const auto& r : res.rows) {
        if (r.failure) continue;
        csv << fmt::format(
            "{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},"
            "{:.6g},{:.6g},{:.6g},{:.6g},{},{:.6g},{:.6g}\n",
            to_string(r.integrator), r.dt, to_string(r.timing), r.paper_setting,
            r.hop_position_err_d, r.pdf_l1, r.pdf_l1_lo, r.pdf_l1_hi, r.mean_u_rel_err,
            r.mean_u_err_lo, r.mean_u_err_hi, r.hop_length_err_d, r.hop_height_err_d,
            r.pdf_noise_floor, r.mean_u_rel_diff, r.mean_u, r.within_1pct, r.wall_s_per_sim_s,
            r.cpu_s_per_sim_s);
    }

    // The summary: reference, orders, the cheapest setting within 1 %, the paper's setting.
    const auto& cfg = res.config;
    nlohmann::ordered_json sum;
    sum["study"] = cfg.name;
    sum["scene"] = res.base_scene;
    sum["mode"] = res.mode;
    sum["N"] = res.n;
    sum["L_m"] = res.length ? nlohmann::ordered_json(*res.length) : nlohmann::ordered_json();
    sum["reference"] = {{"integrator", to_string(cfg.reference.integrator)},
                        {"dt", cfg.reference.dt},
                        {"contact_timing", to_string(cfg.reference.timing)},
                        {"rtol", cfg.reference.rtol},
                        {"atol", cfg.reference.atol},
                        {"mean_u_m_s", res.reference_mean_u},
                        {"self_hop_position_err_d", res.reference_hop_position_err_d},
                        {"self_hop_length_err_d", res.reference_hop_length_err_d},
                        {"self_hop_height_err_d", res.reference_hop_height_err_d},
                        {"pdf_noise_floor_self", res.reference_pdf_noise_floor}};
    std::ostringstream text;
    text << fmt::format("accuracy study '{}' on '{}' ({} mode, N = {}): {} points in {:.1f} s\n",
                        cfg.name, res.base_scene, res.mode, res.n, res.rows.size(),
                        res.wall_seconds);
    text << fmt::format(
        "reference {}: mean u = {:.5g} m/s; its own error (vs 2 dt): "
        "position {:.2g} d, length {:.2g} d, height {:.2g} d\n",
        setting(cfg.reference.integrator, cfg.reference.dt, cfg.reference.timing),
        res.reference_mean_u, res.reference_hop_position_err_d, res.reference_hop_length_err_d,
        res.reference_hop_height_err_d);
    nlohmann::ordered_json orders = nlohmann::ordered_json::array();
    text << "orders of convergence (slope of log error against log dt):\n";
    for (const auto& o : res.orders) {
        orders.push_back({{"integrator", to_string(o.integrator)},
                          {"contact_timing", to_string(o.timing)},
                          {"metric", o.metric},
                          {"order", o.order},
                          {"points", o.points}});
        text << fmt::format("  {:<12} {:<8} {:<20} {:5.2f} ({} points)\n", to_string(o.integrator),
                            to_string(o.timing), o.metric, o.order, o.points);
    }
    sum["orders"] = orders;
    nlohmann::ordered_json failed = nlohmann::ordered_json::array();
    for (const auto& r : res.rows)
        if (r.failure) {
            failed.push_back({{"integrator", to_string(r.integrator)},
                              {"dt", r.dt},
                              {"contact_timing", to_string(r.timing)},
                              {"failure", *r.failure}});
            text << fmt::format("failed: {}: {}\n", setting(r.integrator, r.dt, r.timing),
                                *r.failure);
        }
    sum["failed"] = failed;
    const StudyRow* cheapest = nullptr;
    for (const auto& r : res.rows)
        if (!r.failure && r.within_1pct &&
            (!cheapest || r.wall_s_per_sim_s < cheapest->wall_s_per_sim_s))
            cheapest = &r;
    auto describe = [&](const StudyRow& r) {
        return fmt::format(
            "{}: {:.3g} s/s wall, mean u {:+.2f} % (95 % CI of |err| {:.2f}-{:.2f} %), pdf L1 "
            "{:.3g} (CI {:.3g}-{:.3g}, noise floor {:.3g}), K-th contact {:.2g} d",
            setting(r.integrator, r.dt, r.timing), r.wall_s_per_sim_s, 100 * r.mean_u_rel_diff,
            100 * r.mean_u_err_lo, 100 * r.mean_u_err_hi, r.pdf_l1, r.pdf_l1_lo, r.pdf_l1_hi,
            r.pdf_noise_floor, r.hop_position_err_d);
    };
    if (cheapest) {
        sum["cheapest_within_1pct"] = row_json(*cheapest, res);
        text << "cheapest within 1 % of the reference statistics: " << describe(*cheapest) << "\n";
    } else {
        sum["cheapest_within_1pct"] = nullptr;
        text << "no point is within 1 % of the reference statistics\n";
    }
    const StudyRow* paper = find_row(res, IntegratorKind::rk4, 0.002, CollisionTiming::paper);
    if (paper) {
        nlohmann::ordered_json pj = row_json(*paper, res);
        text << "the paper's setting " << describe(*paper) << "\n";
        for (double f : {0.5, 2.0}) {
            const StudyRow* o =
                find_row(res, IntegratorKind::rk4, 0.002 * f, CollisionTiming::paper);
            if (!o) continue;
            const std::string key = f < 1 ? "vs_half_dt" : "vs_double_dt";
            pj[key] = {
                {"cost_ratio", paper->wall_s_per_sim_s / o->wall_s_per_sim_s},
                {"hop_position_err_ratio", paper->hop_position_err_d / o->hop_position_err_d},
                {"mean_u_rel_err_ratio", paper->mean_u_rel_err / o->mean_u_rel_err}};
            text << fmt::format(
                "  against dt = {:g} s: {:.2f}x the cost, {:.2f}x the K-th contact "
                "error\n",
                0.002 * f, paper->wall_s_per_sim_s / o->wall_s_per_sim_s,
                paper->hop_position_err_d / o->hop_position_err_d);
        }
        if (cheapest)
            pj["vs_cheapest_within_1pct"] = {
                {"cost_ratio", paper->wall_s_per_sim_s / cheapest->wall_s_per_sim_s}};
        sum["paper_setting"] = pj;
    } else {
        sum["paper_setting"] = nullptr;
    }

    auto write = [&](const std::string& name, const std::string& body) {
        write_atomically((fs::path(dir) / name).string(), body);
    };
    write("accuracy.json", json_text(rows));
    write("accuracy.csv", csv.str());
    write("summary.json", json_text(sum));
    return text.str();
}

}  // namespace bedload::app

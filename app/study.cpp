// The accuracy study's runs: the fixed-sequence hop runs of every point in a pool of
// threads, the seeds' ensembles as child runs of the sweep's runner, then each point's
// timing (one run at a time, nothing else running), its errors against the reference, and
// the orders of convergence.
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
#include <thread>

#include "app/study_statistics.hpp"
#include "app/sweep_plan.hpp"
#include "app/sweep_runner.hpp"
#include "engine/rng.hpp"
#include "engine/simulation.hpp"
#include "report/checks.hpp"
#include "runfile/reader.hpp"
#include "runfile/schema.hpp"

namespace bedload::app {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

}  // namespace

std::string setting(IntegratorKind k, double dt, CollisionTiming c) {
    return fmt::format("{}/{:g}/{}", to_string(k), dt, to_string(c));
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

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
    double m = 0;
    for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, std::abs(a[k] - b[k]));
    return m;
}

// The statistics scene with N and L fixed once, at the base scene's own settings, and
// the initial states of each seed.
struct StudyBase {
    Scene eff;
    std::vector<std::vector<InitialState>> initial;
};

StudyBase resolve_base(const StudyConfig& cfg, StudyResult& res) {
    const Scene base = load_scene_file(cfg.scene_path, cfg.scene_set);
    res.base_scene = base.name;
    res.mode = to_string(base.mode);
    if (!base.effects.bed_rebound)
        throw InputError(
            fmt::format("{}: the study's hops need the effect 'bed_rebound'", cfg.scene_path));
    std::optional<Prerun> prerun;
    StudyBase out{resolve_scene(base, prerun), {}};
    const Scene& eff = out.eff;
    res.n = std::size_t(*eff.particles.count);
    res.length = eff.mode == Mode::group ? eff.domain.length : std::nullopt;
    out.initial.resize(std::size_t(cfg.statistics.seeds));
    for (int k = 0; k < cfg.statistics.seeds; ++k) {
        if (eff.mode != Mode::group) continue;
        out.initial[std::size_t(k)] =
            eff.particles.initial.empty()
                ? place_group(eff, *prerun, eff.run.seed + std::uint64_t(k))
                : eff.particles.initial;
    }
    return out;
}

// The hop scene: one particle, flat contact level, the fixed sequence of angles.
Scene hop_scene_of(const Scene& eff, const StudyConfig& cfg) {
    Scene hop = eff;
    hop.mode = Mode::single;
    hop.effects.particle_collisions = hop.effects.periodic_x = false;
    hop.particles.initial.clear();
    hop.particles.count = 1;
    hop.domain.length.reset();
    hop.bed.model = BedModel::sequence;
    hop.bed.alpha_sequence_deg = cfg.hops.alpha_sequence_deg;
    return hop;
}

// The reference, the reference at twice its dt (its own error), then the sweep.
std::vector<std::unique_ptr<Point>> make_points(const StudyConfig& cfg, const Scene& eff) {
    const Scene hop = hop_scene_of(eff, cfg);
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
    return points;
}

// Counts finished jobs and reports the fraction done.
struct Progress {
    Progress(double total, const std::function<void(double)>& callback)
        : total_work(total), report(callback) {}

    double total_work;
    const std::function<void(double)>& report;
    std::atomic<std::size_t> done{0};
    std::mutex mutex;

    void tick() {
        const std::size_t n = ++done;
        if (report) {
            std::lock_guard<std::mutex> lock(mutex);
            report(double(n) / total_work);
        }
    }
};

// The hop runs (deterministic, in this process): one per point, on cfg.threads threads.
void run_hop_jobs(const StudyConfig& cfg, const std::vector<std::unique_ptr<Point>>& points,
                  Progress& bar) {
    std::atomic<std::size_t> next{0};
    auto worker = [&]() {
        for (std::size_t j; (j = next++) < points.size();) {
            Point& p = *points[j];
            try {
                p.hops = run_hops(p.hop_scene, cfg.hops.count);
            } catch (const std::exception& e) {
                std::lock_guard<std::mutex> lock(p.mutex);
                if (!p.failure) p.failure = e.what();
            }
            bar.tick();
        }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < std::max(1, cfg.threads); ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
}

// The scene of one seed of a point's ensemble: its seed and initial states, one statistics
// block from the spin-up to the end (so that the run's statistics are the whole run's), no
// trajectories or events (nothing reads them).
Scene seed_scene(const StudyConfig& cfg, const StudyBase& base, const Point& p, int seed) {
    Scene sc = p.stats_scene;
    sc.run.seed = base.eff.run.seed + std::uint64_t(seed);
    if (sc.mode == Mode::group) sc.particles.initial = base.initial[std::size_t(seed)];
    const double dt = sc.numerics.dt;
    const auto total = std::llround(cfg.statistics.t_end / dt);
    const auto spin = std::llround(cfg.statistics.spin_up / dt);
    sc.run.t_end = cfg.statistics.t_end;
    sc.run.spin_up = cfg.statistics.spin_up;
    sc.run.block = double(std::max<long long>(1, total - spin)) * dt;
    sc.run.min_blocks = 1;
    sc.output.trajectories = false;
    sc.output.events = false;
    return sc;
}

// A seed's statistics from its run file.
SeedStatistics read_seed(const std::string& path) {
    RunFileReader r(path);
    SeedStatistics out;
    out.pdf = r.doubles(run_schema::stats::profile.existence_pdf);
    out.mean_u = r.number(run_schema::stats::mean_u);
    out.simulated = r.number(run_schema::stats::duration);
    return out;
}

// The last line of a run's standard error: why it failed.
std::string failure_of(const ChildRun& run, int status) {
    std::ifstream in(run.log);
    std::string line, last;
    while (std::getline(in, line))
        if (!line.empty()) last = line;
    return fmt::format("its run {} ended with status {}{}", run.output, status,
                       last.empty() ? "" : ": " + last);
}

// The ensembles: every point's seeds as child runs of the sweep's runner (app/sweep_runner.*)
// in `run_dir`, cfg.threads at a time with one thread each, the most expensive first. A run
// whose file is up to date is not run again.
void run_ensembles(const StudyConfig& cfg, const StudyBase& base, std::size_t n,
                   const std::vector<std::unique_ptr<Point>>& points, const fs::path& run_dir,
                   Progress& bar) {
    struct Job {
        Point* point;
        int seed;
        double cost;
    };
    std::vector<Job> jobs;
    std::vector<ChildRun> runs;
    std::vector<Scene> scenes;
    fs::create_directories(run_dir);
    for (std::size_t i = 0; i < points.size(); ++i) {
        Point& p = *points[i];
        if (!p.stats) continue;
        const double per_step = p.integrator == IntegratorKind::rk45 ? 4.0 : 1.0;
        for (int k = 0; k < cfg.statistics.seeds; ++k) {
            const std::string name = fmt::format("p{:03}_s{:02}", i, k);
            jobs.push_back({&p, k, per_step * double(n) * cfg.statistics.t_end / p.dt});
            runs.push_back({(run_dir / (name + ".yaml")).string(),
                            (run_dir / (name + ".h5")).string(),
                            (run_dir / (name + ".err")).string()});
            scenes.push_back(seed_scene(cfg, base, p, k));
        }
    }
    std::vector<std::size_t> pending;
    for (std::size_t j = 0; j < runs.size(); ++j) {
        std::ofstream(runs[j].scene) << emit_scene(scenes[j]);
        if (run_file_up_to_date(runs[j].output, scenes[j])) {
            bar.tick();
            continue;
        }
        std::error_code ec;
        fs::remove(runs[j].output, ec);
        pending.push_back(j);
    }
    std::stable_sort(pending.begin(), pending.end(),
                     [&](std::size_t a, std::size_t b) { return jobs[a].cost > jobs[b].cost; });
    const auto results = run_local(report::running_binary(), runs, pending,
                                   std::max(1, cfg.threads), 1, [&](std::size_t) { bar.tick(); });
    for (std::size_t j = 0; j < runs.size(); ++j) {
        Point& p = *jobs[j].point;
        const bool ran = std::find(pending.begin(), pending.end(), j) != pending.end();
        try {
            if (ran && results[j].status != 0)
                throw std::runtime_error(failure_of(runs[j], results[j].status));
            p.seeds[std::size_t(jobs[j].seed)] = read_seed(runs[j].output);
        } catch (const std::exception& e) {
            if (!p.failure) p.failure = e.what();
        }
    }
}

// The reference's own error: the reference against itself at twice its dt.
void reference_errors(StudyResult& res, const Point& ref, const Point& ref2, double bin_width,
                      std::size_t kk) {
    res.reference_mean_u = moments(ref.seeds).mean_u;
    res.reference_hop_position_err_d =
        std::abs(ref2.hops->contact_x_d[kk] - ref.hops->contact_x_d[kk]);
    res.reference_hop_length_err_d = max_abs_diff(ref2.hops->length_d, ref.hops->length_d);
    res.reference_hop_height_err_d = max_abs_diff(ref2.hops->height_d, ref.hops->height_d);
    res.reference_pdf_noise_floor = self_noise_floor(moments(ref.seeds), bin_width);
}

// Wall time per simulated second, best of several repeats, one point at a time.
void time_point(const StudyConfig& cfg, const StudyBase& base, Point& p, StudyRow& row) {
    try {
        Scene sc = p.stats_scene;
        if (sc.mode == Mode::group) sc.particles.initial = base.initial[0];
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

// Orders of convergence of the deterministic hop metrics, per series, above the
// reference's own error (ten times it).
void convergence_orders(const StudyConfig& cfg, StudyResult& res) {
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
}

}  // namespace

StudyResult run_accuracy_study(const StudyConfig& cfg, const std::string& run_dir,
                               const std::function<void(double)>& progress) {
    const auto wall0 = Clock::now();
    StudyResult res;
    res.config = cfg;
    const StudyBase base = resolve_base(cfg, res);
    const auto points = make_points(cfg, base.eff);
    // Progress: the hop runs, the seeds' runs, then each point's timing.
    std::size_t seed_runs = 0;
    for (const auto& p : points) seed_runs += p->stats ? std::size_t(cfg.statistics.seeds) : 0;
    const auto bar =
        std::make_unique<Progress>(double(points.size() + seed_runs + points.size() - 2), progress);
    run_hop_jobs(cfg, points, *bar);
    run_ensembles(cfg, base, res.n, points, run_dir, *bar);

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
    const double bw = base.eff.stats.bin_width_d;
    const std::size_t kk = std::size_t(cfg.hops.count) - 1;
    reference_errors(res, ref, ref2, bw, kk);

    for (std::size_t i = 2; i < points.size(); ++i) {
        Point& p = *points[i];
        StudyRow row{p.integrator, p.dt, p.timing, false, std::nullopt};
        row.paper_setting = p.integrator == IntegratorKind::rk4 && std::abs(p.dt - 0.002) < 1e-12 &&
                            p.timing == CollisionTiming::paper;
        if (!p.failure) time_point(cfg, base, p, row);
        bar->tick();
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
    convergence_orders(cfg, res);
    res.wall_seconds = std::chrono::duration<double>(Clock::now() - wall0).count();
    return res;
}

}  // namespace bedload::app

// bedload sweep SWEEP.yaml -o DIR [--jobs J] [--set key=value]... (docs/sweep.md)
#include <fmt/format.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "app/commands.hpp"
#include "app/sweep_mpi.hpp"
#include "app/sweep_plan.hpp"
#include "app/sweep_runner.hpp"
#include "app/sweep_summary.hpp"
#include "report/checks.hpp"
#include "runfile/reader.hpp"

namespace bedload::app {

namespace fs = std::filesystem;

namespace {

struct SweepOptions {
    std::string file, dir;
    std::vector<std::string> overrides;
    int jobs = 1;
};

// Writes `text` to `path` unless the file already says exactly that.
void write_if_changed(const fs::path& path, const std::string& text) {
    {
        std::ifstream in(path);
        std::stringstream old;
        old << in.rdbuf();
        if (in && old.str() == text) return;
    }
    std::ofstream out(path.string() + ".tmp");
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write " + path.string());
    fs::rename(path.string() + ".tmp", path);
}

// The child runs, and the scene files they read (rewritten only when they change).
std::vector<ChildRun> child_runs(const SweepPlan& plan, const fs::path& dir) {
    std::vector<ChildRun> out;
    for (const SweepRun& r : plan.runs)
        out.push_back({(dir / "scenes" / (r.name + ".yaml")).string(),
                       (dir / "runs" / (r.name + ".h5")).string(),
                       (dir / "logs" / (r.name + ".err")).string()});
    return out;
}

// Prepares DIR and returns the runs to do: every run without an up-to-date file. Stale
// files are removed, so that they cannot be taken for results.
std::vector<std::size_t> prepare(const SweepPlan& plan, const fs::path& dir,
                                 const std::vector<ChildRun>& runs) {
    for (const char* sub : {"runs", "scenes", "logs"}) fs::create_directories(dir / sub);
    std::vector<std::size_t> pending;
    for (std::size_t i = 0; i < plan.runs.size(); ++i) {
        const Scene& s = scene_of(plan, plan.runs[i]);
        write_if_changed(runs[i].scene, emit_scene(s));
        if (run_file_up_to_date(runs[i].output, s)) continue;
        std::error_code ec;
        fs::remove(runs[i].output, ec);
        pending.push_back(i);
    }
    return pending;
}

void write_timing(const fs::path& path, const SweepPlan& plan,
                  const std::vector<ChildResult>& results, double wall, int ranks, int jobs,
                  int threads) {
    nlohmann::ordered_json j;
    j["wall_s"] = wall;
    j["ranks"] = ranks;
    j["jobs_per_rank"] = jobs;
    j["threads_per_run"] = threads;
    // CPU time, user and system: this process's own (on rank 0 under MPI: the plan, the
    // resume check, its share of handing out runs, the summary) and its runs'.
    auto cpu = [](int who) {
        rusage u{};
        getrusage(who, &u);
        const auto seconds = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * t.tv_usec; };
        return seconds(u.ru_utime) + seconds(u.ru_stime);
    };
    j["sweep_cpu_s"] = cpu(RUSAGE_SELF);
    j["runs_cpu_s"] = cpu(RUSAGE_CHILDREN);
    j["runs"] = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < results.size(); ++i)
        if (results[i].ran)
            j["runs"].push_back({{"run", plan.runs[i].name},
                                 {"rank", results[i].rank},
                                 {"status", results[i].status},
                                 {"wall_s", results[i].wall_s}});
    std::ofstream(path) << j.dump(2) << "\n";
}

void sweep(const SweepOptions& o) {
    const double t0 = monotonic_seconds();
    const SweepPlan plan = plan_sweep(load_sweep_file(o.file, o.overrides));
    const fs::path dir = o.dir;
    const auto runs = child_runs(plan, dir);
    MpiWorld world;
    const bool distributed = launched_by_mpirun();
    if (distributed) world = mpi_start();
    std::vector<std::size_t> pending;
    bool ok = true;
    std::string why;
    if (world.rank == 0) try {
            pending = prepare(plan, dir, runs);
        } catch (const std::exception& e) {
            ok = false;
            why = e.what();
        }
    if (distributed) ok = mpi_share(ok, pending);
    if (!ok) {
        if (distributed) mpi_stop();
        throw std::runtime_error(world.rank == 0 ? why : "rank 0 could not prepare the sweep");
    }
    // Bound ranks see only their own cores; unbound ones share the node's.
    const int cores = available_cores();
    const bool bound = distributed && cores < int(std::thread::hardware_concurrency());
    const int share = bound ? cores : cores / std::max(1, distributed ? world.local_size : 1);
    const int threads = std::max(1, share / std::max(1, o.jobs));
    const std::string binary = report::running_binary();
    stop_on_signals();
    // Each run's file is read as it ends, while the next runs (the summary's reading).
    RunReads reads;
    std::vector<ChildResult> results =
        distributed ? run_distributed(world, binary, runs, pending, o.jobs, threads)
                    : run_local(binary, runs, pending, o.jobs, threads,
                                [&](std::size_t task) { reads.read(runs[task].output); });
    if (distributed) mpi_stop();
    if (world.rank != 0) return;
    write_summary(plan, dir.string(), &reads);
    write_timing(dir / "timing.json", plan, results, monotonic_seconds() - t0, world.size, o.jobs,
                 threads);
    std::vector<std::string> failed;
    for (std::size_t i : pending)
        if (!results[i].ran || results[i].status != 0) failed.push_back(runs[i].log);
    fmt::print("{}: sweep {}, {} points x {} replicas{}: {} runs done, {} up to date, {} failed\n",
               (dir / "sweep.h5").string(), plan.file.name, plan.points.size(), plan.file.replicas,
               plan.file.single ? " (+ single)" : "", pending.size() - failed.size(),
               plan.runs.size() - pending.size(), failed.size());
    if (!failed.empty())
        throw std::runtime_error(fmt::format("{} of {} runs failed (first: see {})", failed.size(),
                                             pending.size(), failed.front()));
}

}  // namespace

void register_sweep(CLI::App& app) {
    auto o = std::make_shared<SweepOptions>();
    CLI::App* cmd = app.add_subcommand(
        "sweep", "Run a scene over points and replicas; summarise them (docs/sweep.md)");
    cmd->add_option("sweep", o->file, "SWEEP.yaml")->required();
    cmd->add_option("-o,--output", o->dir, "the sweep's directory (DIR)")->required();
    cmd->add_option("--jobs", o->jobs, "runs at once (per MPI rank), cores/J threads each")
        ->check(CLI::Range(1, 1024));
    cmd->add_option("--set", o->overrides, "override a key of the sweep file: key=value");
    cmd->callback([o]() { sweep(*o); });
}

}  // namespace bedload::app

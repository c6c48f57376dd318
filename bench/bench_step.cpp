// Engine benchmarks at scale (`make bench`, docs/bench.md). Items per second
// = particle-steps per second, and every name carries its particle count N as an argument,
// e.g. Step/full_physics/100000/real_time. The machine is noisy: read each figure as a ratio
// to a baseline measured in the same run (the bare kernel, the sweep against all pairs, one
// thread against two); report/ does, in its cost-against-N section.
//
//  Kernel/bare_rk4/N          the baseline: classical RK4 with log-law drag and gravity over
//                             structure-of-arrays doubles, one vectorised loop (libmvec's
//                             _ZGVeN8v_log on AVX-512), no contacts, no bookkeeping
//  Step/full_physics/N        one whole engine step, the paper's physics (RK4, log-law drag,
//                             geometric bed rebound, stopping, pair collisions, periodic x,
//                             `paper` contact timing) at table 1's density scaled up, 1 thread
//  Step/full_physics_ordered/N            the same with `ordered` contact timing
//  Step/full_physics_shuffled/N           particle index order unrelated to x order
//  Step/dense/N               tau* = 1 and ten times the particle density (configs/
//                             dense_bed_load.yaml), so that collisions are frequent
//  Step/all_pairs/N           full_physics with the all-pairs broad phase (the oracle),
//                             started from the sweep's spun-up state
//  Step/full_physics_threads/N/threads:T  full_physics on T OpenMP threads
//  Ratios/interleaved/N       blocks of the bare kernel, full_physics on one thread and on
//                             two, taking turns: the ratios with the machine's drift removed
//  Ratios/scaling_1e6_to_1e4  full_physics at 1e4 and at 1e6 in alternating blocks, one
//                             thread: the cost per particle-step at 1e6 over that at 1e4
//  Ratios/scaling_1e6_to_1e4_dense        the same for the dense flow
//  Ratios/storage_sort/N      from a shuffled start, an engine that sorts its storage into
//                             x order and one that never does, in alternating blocks
//  Ratios/sweep_by_offset/N   dense flow: the pair sweep by offset and one place at a time,
//                             in alternating blocks (the same run, checked)
//  Memory/full_physics/N      resident bytes per particle of an engine (trajectories aside)
//  Output/trajectory_{double,float32}/N   run-file frames: seconds and bytes per frame
//  GroupRun_table1, SingleRun_table1      the table-1 runs to convergence
//
// Counters: N, dt_s, threads, collisions and bed impacts per step, operator-new calls per
// step (the target is none inside a step), the first step's wall time. The context records
// the CPU model, the core count, dt, the instruction set of the build and the densities.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <numeric>
#include <string>
#include <thread>
#include <vector>

#include "bench/alloc_counter.hpp"
#include "bench/bare_kernel.hpp"
#include "bench/step_setup.hpp"
#include "core/simd_math.hpp"
#include "engine/simulation.hpp"

namespace bedload::bench {

namespace {

// One engine step per iteration, on `threads` OpenMP threads.
void step_benchmark(benchmark::State& state, const Variant& v, int threads) {
    const int n = int(state.range(0));
    Spun* sp = spun(v, n, state);
    if (!sp) return;
    Engine& e = *sp->engine;
    const Threads scope(threads);
    const ContactCounters c0 = e.contacts().counters();
    const std::uint64_t lanes0 = e.contacts().lane_steps(),
                        fallbacks0 = e.contacts().lane_fallbacks();
    const std::uint64_t fused0 = e.contacts().fused_steps(),
                        unfused0 = e.contacts().fused_fallbacks();
    const std::uint64_t k0 = sp->step;
    // Counted around each step only: the harness allocates a dozen times per benchmark
    // run between its iterations, which is not the engine's doing.
    std::uint64_t in_steps = 0;
    for (auto _ : state) {
        const std::uint64_t before = bench::allocations();
        e.step(sp->step++, true);
        in_steps += bench::allocations() - before;
    }
    const double steps = double(sp->step - k0);
    const ContactCounters& c1 = e.contacts().counters();
    state.SetItemsProcessed(std::int64_t(state.iterations()) * n);
    common_counters(state, n, e.dt());
    state.counters["threads"] = threads;
    state.counters["particles_per_m"] = v.density();
    state.counters["shuffled_start"] = v.shuffled;
    state.counters["collisions_per_step"] =
        double(c1.particle_collisions - c0.particle_collisions) / steps;
    state.counters["bed_impacts_per_step"] = double(c1.bed_impacts - c0.bed_impacts) / steps;
    state.counters["allocations_per_step"] = double(in_steps) / steps;
    // Steps whose contacts ran in parallel lanes, and lane steps undone and run serially.
    state.counters["lane_steps"] = double(e.contacts().lane_steps() - lanes0) / steps;
    state.counters["lane_fallbacks"] = double(e.contacts().lane_fallbacks() - fallbacks0) / steps;
    // Steps whose contacts ran fused into the integrator's pass (N >= 262144),
    // and those undone and run after it.
    state.counters["fused_steps"] = double(e.contacts().fused_steps() - fused0) / steps;
    state.counters["fused_fallbacks"] = double(e.contacts().fused_fallbacks() - unfused0) / steps;
    state.counters["first_step_ms"] = sp->first_step_s * 1e3;
}

void BareKernelRK4(benchmark::State& state) {
    const int n = int(state.range(0));
    BareKernel k(n);
    for (auto _ : state) {
        k.step();
        benchmark::DoNotOptimize(k.x_end.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * n);
    common_counters(state, n, k.dt);
    state.counters["threads"] = 1;
}

// ---- Ratios measured interleaved. The machine's speed drifts (by up to 2x over minutes,
// and its two cores differ at times), so ratios of benchmarks run one after another
// carry that drift. Here blocks of steps of the bare kernel, the engine on one thread
// and the engine on two take turns, each block timed on its own, and the ratios are
// those of the summed times.

constexpr int kInterleavedBlock = 10;  // steps per block

// How far apart the machine put the two threads' cores: the round trip of a flag between
// them, in ns. The engine's threads share lines every step (the serial parts between its
// parallel stages, the contacts' lanes), the bare kernel's none, so cores placed far apart
// cost the engine's two-thread factor and not the bare kernel's (docs/bench.md, "The
// cores' round trip"). NaN without two threads.
double core_round_trip_ns() {
    if (cores() < 2) return std::nan("");
    constexpr int kTrips = 20000;
    std::atomic<int> flag{0};
    double ns = 0;
#pragma omp parallel num_threads(2)
    {
        if (omp_get_thread_num() == 0) {
            const auto t0 = Clock::now();
            for (int k = 0; k < kTrips; ++k) {
                flag.store(1, std::memory_order_release);
                while (flag.load(std::memory_order_acquire) != 0) {
                }
            }
            ns = 1e9 * seconds_since(t0) / kTrips;
            flag.store(-1, std::memory_order_release);
        } else {
            for (;;) {
                const int f = flag.load(std::memory_order_acquire);
                if (f < 0) break;
                if (f == 1) flag.store(0, std::memory_order_release);
            }
        }
    }
    return ns;
}

void InterleavedRatios(benchmark::State& state) {
    const int n = int(state.range(0));
    Spun* sp = spun(Variant{"full_physics"}, n, state);
    if (!sp) return;
    Engine& e = *sp->engine;
    BareKernel bare(n);
    const int two = std::min(2, cores());
    // The bare kernel on one thread, the engine on one and on two, the bare kernel on two.
    constexpr int kModes = 4;
    double seconds[kModes] = {0, 0, 0, 0};
    // The engine's own stage timers, on one thread and on two: where the speed-up is lost.
    const auto stages = [&e] {
        return std::array<double, 4>{e.times().forces_integration, e.contacts().bed_seconds(),
                                     e.contacts().pair_seconds(), e.times().statistics};
    };
    std::array<double, 4> stage_seconds[kModes] = {};
    // Each iteration's own ratios, for their medians: a core slowed by the machine for a
    // few blocks moves the ratio of the sums, and moves the median far less.
    std::vector<double> two_to_one, bare_two_to_one;
    const double round_trip_before = core_round_trip_ns();
    for (auto _ : state) {
        double block_seconds[kModes] = {0, 0, 0, 0};
        for (int mode = 0; mode < kModes; ++mode) {
            const Threads scope(mode >= 2 ? two : 1);
            const std::array<double, 4> before = stages();
            const auto t0 = Clock::now();
            for (int k = 0; k < kInterleavedBlock; ++k) {
                if (mode == 1 || mode == 2) {
                    e.step(sp->step++, true);
                    continue;
                }
                if (mode == 0)
                    bare.step();
                else
                    bare.step_on_all_threads();
                benchmark::DoNotOptimize(bare.x_end.data());
                benchmark::ClobberMemory();
            }
            block_seconds[mode] = seconds_since(t0);
            seconds[mode] += block_seconds[mode];
            const std::array<double, 4> after = stages();
            for (std::size_t k = 0; k < 4; ++k) stage_seconds[mode][k] += after[k] - before[k];
        }
        two_to_one.push_back(block_seconds[1] / block_seconds[2]);
        bare_two_to_one.push_back(block_seconds[0] / block_seconds[3]);
    }
    const auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        const std::size_t m = v.size() / 2;
        return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
    };
    const double steps = double(state.iterations()) * kInterleavedBlock * n;
    common_counters(state, n, e.dt());
    state.counters["two_threads"] = two;  // not "threads": the row is one benchmark
    state.counters["bare_per_s"] = steps / seconds[0];
    state.counters["one_thread_per_s"] = steps / seconds[1];
    state.counters["two_threads_per_s"] = steps / seconds[2];
    state.counters["one_thread_to_bare"] = seconds[0] / seconds[1];
    state.counters["two_threads_to_one"] = seconds[1] / seconds[2];
    // What the machine's two cores give a loop that shares nothing, in the same minute:
    // when the cores run at different speeds (they do, at times), this says so.
    state.counters["bare_two_threads_per_s"] = steps / seconds[3];
    state.counters["bare_two_threads_to_one"] = seconds[0] / seconds[3];
    state.counters["two_threads_to_one_median"] = median(two_to_one);
    state.counters["core_round_trip_ns_before"] = round_trip_before;
    state.counters["core_round_trip_ns_after"] = core_round_trip_ns();
    state.counters["bare_two_threads_to_one_median"] = median(bare_two_to_one);
    // Per stage: its share of the one-thread step, and its own two-thread speed-up.
    const char* names[4] = {"kernel", "bed", "pairs", "statistics"};
    for (std::size_t k = 0; k < 4; ++k) {
        state.counters[fmt::format("share_{}", names[k])] = stage_seconds[1][k] / seconds[1];
        state.counters[fmt::format("speedup_{}", names[k])] =
            stage_seconds[1][k] / stage_seconds[2][k];
    }
    const auto rest = [&](int mode) {
        double timed = 0;
        for (double t : stage_seconds[mode]) timed += t;
        return seconds[mode] - timed;
    };
    state.counters["share_rest"] = rest(1) / seconds[1];
    state.counters["speedup_rest"] = rest(1) / rest(2);
}

// The O(N) target as one measurement: an engine at N = 1e4 and one at 1e6, both spun up,
// step in alternating blocks of about the same wall time (500 and 5 steps), one thread.
void InterleavedScaling(benchmark::State& state, const Variant& v) {
    spun_cache().reset();  // two engines of their own; no third one alive
    const Threads one(1);
    const std::unique_ptr<Spun> systems[2] = {fresh(v, 10000), fresh(v, 1000000)};
    const int block[2] = {500, 5};
    double seconds[2] = {0, 0}, particle_steps[2] = {0, 0};
    for (const auto& sp : systems) spin_up(*sp);
    for (auto _ : state)
        for (int k = 0; k < 2; ++k) {
            Spun& sp = *systems[k];
            const auto t0 = Clock::now();
            for (int m = 0; m < block[k]; ++m) sp.engine->step(sp.step++, true);
            seconds[k] += seconds_since(t0);
            particle_steps[k] += double(block[k]) * double(sp.engine->state().size());
        }
    common_counters(state, 1000000, systems[1]->engine->dt());
    state.counters["small_per_s"] = particle_steps[0] / seconds[0];
    state.counters["large_per_s"] = particle_steps[1] / seconds[1];
    // Cost per particle-step at 1e6 over the cost at 1e4 (the target is <= 1.3).
    state.counters["cost_ratio"] =
        (seconds[1] / particle_steps[1]) / (seconds[0] / particle_steps[0]);
}

// The sort of the storage into x order (engine/storage_order.hpp) as one measurement:
// two engines from the same shuffled start (index order unrelated to x order, as after
// a long run), one sorting its storage every kStorageSortInterval steps and one never,
// step in alternating blocks of that many steps, one thread. The sorting engine pays for
// its sorts, one per block.
void InterleavedStorageSort(benchmark::State& state) {
    const int n = int(state.range(0));
    spun_cache().reset();  // two engines of their own; no third one alive
    const Threads one(1);
    const Variant v{"full_physics_shuffled", CollisionTiming::paper, false, true};
    const std::unique_ptr<Spun> systems[2] = {fresh(v, n), fresh(v, n)};
    systems[1]->engine->set_storage_sort_interval(0);
    for (const auto& sp : systems) spin_up(*sp);
    const std::uint64_t sorts0 = systems[0]->engine->storage_sorts();
    double seconds[2] = {0, 0};
    for (auto _ : state)
        for (int k = 0; k < 2; ++k) {
            Spun& sp = *systems[k];
            const auto t0 = Clock::now();
            for (std::uint32_t m = 0; m < kStorageSortInterval; ++m)
                sp.engine->step(sp.step++, true);
            seconds[k] += seconds_since(t0);
        }
    const double steps = double(state.iterations()) * double(kStorageSortInterval) * n;
    common_counters(state, n, systems[0]->engine->dt());
    state.counters["threads"] = 1;
    state.counters["sort_interval_steps"] = kStorageSortInterval;
    state.counters["sorts_per_block"] =
        double(systems[0]->engine->storage_sorts() - sorts0) / double(state.iterations());
    state.counters["sorted_per_s"] = steps / seconds[0];
    state.counters["unsorted_per_s"] = steps / seconds[1];
    state.counters["sorted_to_unsorted"] = seconds[1] / seconds[0];
}

// The pair sweep by offset (scheduler.cpp, sweep_by_offset) as one measurement: two
// dense-flow engines from the same start, one sweeping its dense chunks by offset and one
// a place at a time, step in alternating blocks of 10 steps, one thread. Their runs must
// stay bitwise the same (the same pairs are found either way); the benchmark fails if not.
void InterleavedSweepByOffset(benchmark::State& state) {
    const int n = int(state.range(0));
    spun_cache().reset();  // two engines of their own; no third one alive
    const Threads one(1);
    const Variant v{"dense", CollisionTiming::paper, true};
    const std::unique_ptr<Spun> systems[2] = {fresh(v, n), fresh(v, n)};
    systems[1]->engine->set_sweep_by_offset(false);
    for (const auto& sp : systems) spin_up(*sp);
    constexpr int block = 10;
    double seconds[2] = {0, 0};
    for (auto _ : state)
        for (int k = 0; k < 2; ++k) {
            Spun& sp = *systems[k];
            const auto t0 = Clock::now();
            for (int m = 0; m < block; ++m) sp.engine->step(sp.step++, true);
            seconds[k] += seconds_since(t0);
        }
    const auto& a = systems[0]->engine->state();
    const auto& b = systems[1]->engine->state();
    if (a.x != b.x || a.y != b.y || a.u != b.u || a.v != b.v) {
        state.SkipWithError("the sweep by offset changed the run");
        return;
    }
    const double steps = double(state.iterations()) * block * n;
    common_counters(state, n, systems[0]->engine->dt());
    state.counters["threads"] = 1;
    state.counters["chunks_by_offset_per_step"] =
        double(systems[0]->engine->contacts().chunks_swept_by_offset()) / double(systems[0]->step);
    state.counters["by_offset_per_s"] = steps / seconds[0];
    state.counters["by_place_per_s"] = steps / seconds[1];
    state.counters["by_offset_to_by_place"] = seconds[1] / seconds[0];
}

// ---- Registration, in the order they run.

std::string cpu_model() {
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("model name", 0) == 0) {
            const auto colon = line.find(':');
            if (colon != std::string::npos) {
                const auto start = line.find_first_not_of(' ', colon + 1);
                return start == std::string::npos ? "" : line.substr(start);
            }
        }
    return "unknown";
}

void register_all() {
    benchmark::AddCustomContext("cpu_model", cpu_model());
    benchmark::AddCustomContext("cores", std::to_string(cores()));
    benchmark::AddCustomContext("dt_s", fmt::format("{}", Scene{}.numerics.dt));
#ifdef BEDLOAD_ARCH_NAME
    benchmark::AddCustomContext("bedload_arch", BEDLOAD_ARCH_NAME);
#endif
    benchmark::AddCustomContext("table1_particles_per_m", fmt::format("{:.6g}", kTable1Density));
    benchmark::AddCustomContext("dense_particles_per_m",
                                fmt::format("{:.6g}", kTable1Density * kDenseFactor));
    benchmark::AddCustomContext("spin_up_steps", std::to_string(kSpinUpSteps));
    // Unbound, the one-thread benchmarks migrate between the cores and lose their caches
    // (docs/bench.md): `make bench` binds the threads to cores.
    const char* bind = std::getenv("OMP_PROC_BIND");
    const char* places = std::getenv("OMP_PLACES");
    benchmark::AddCustomContext("omp_proc_bind", bind ? bind : "(unset)");
    benchmark::AddCustomContext("omp_places", places ? places : "(unset)");
    benchmark::AddCustomContext("lammps_anchor_particle_steps_per_s",
                                "16.6e6 (quoted, one core; not measured)");

    // Memory first, while the heap is still small.
    // A fixed iteration count: Google Benchmark calls the function once (one engine built).
    benchmark::RegisterBenchmark("Memory/full_physics", MemoryFullPhysics)
        ->Arg(1000000)
        ->Iterations(2)
        ->UseRealTime();

    for (int n : {1000, 10000, 100000, 1000000})
        benchmark::RegisterBenchmark("Kernel/bare_rk4", BareKernelRK4)->Arg(n)->UseRealTime();

    const auto step = [](const Variant& v, int n, int threads = 1) {
        benchmark::RegisterBenchmark(
            ("Step/" + v.family).c_str(),
            [v, threads](benchmark::State& st) { step_benchmark(st, v, threads); })
            ->Arg(n)
            ->UseRealTime();
    };
    const auto threaded = [](const Variant& v, int n) {
        for (int t : {1, 2})
            benchmark::RegisterBenchmark(("Step/" + v.family + "_threads").c_str(),
                                         [v, t](benchmark::State& st) { step_benchmark(st, v, t); })
                ->Args({n, t})
                ->ArgNames({"", "threads"})
                ->UseRealTime();
    };
    const Variant full{"full_physics"};
    const Variant all_pairs{"all_pairs", CollisionTiming::paper, false, false, true};
    // The sweep and all pairs at each N in turn; the thread pairs reuse the spun-up engine.
    for (int n : {10, 100, 1000, 10000, 100000, 1000000}) {
        step(full, n);
        if (n <= 10000) step(all_pairs, n);
        if (n >= 100000) threaded(full, n);
    }
    const Variant shuffled{"full_physics_shuffled", CollisionTiming::paper, false, true};
    for (int n : {1000, 10000, 100000, 1000000}) step(shuffled, n);
    const Variant ordered{"full_physics_ordered", CollisionTiming::ordered};
    for (int n : {10, 100, 1000, 10000, 100000, 1000000}) step(ordered, n);
    const Variant dense{"dense", CollisionTiming::paper, true};
    for (int n : {100, 1000, 10000, 100000, 1000000}) step(dense, n);

    for (const auto& [n, iterations] :
         {std::pair{10000, 200}, {20000, 100}, {40000, 50}, {100000, 20}, {1000000, 4}})
        benchmark::RegisterBenchmark("Ratios/interleaved", InterleavedRatios)
            ->Arg(n)
            ->Iterations(iterations)
            ->UseRealTime();
    benchmark::RegisterBenchmark("Ratios/scaling_1e6_to_1e4",
                                 [full](benchmark::State& st) { InterleavedScaling(st, full); })
        ->Iterations(6)
        ->UseRealTime();
    // The same for the dense flow, whose collisions are ten times as many a particle: what
    // grows faster than N there shows here first (no target: table 1's is the one).
    benchmark::RegisterBenchmark("Ratios/scaling_1e6_to_1e4_dense",
                                 [dense](benchmark::State& st) { InterleavedScaling(st, dense); })
        ->Iterations(4)
        ->UseRealTime();
    for (const auto& [n, iterations] : {std::pair{100000, 10}, {1000000, 2}})
        benchmark::RegisterBenchmark("Ratios/storage_sort", InterleavedStorageSort)
            ->Arg(n)
            ->Iterations(iterations)
            ->UseRealTime();

    for (const auto& [n, iterations] : {std::pair{10000, 100}, {100000, 10}, {1000000, 2}})
        benchmark::RegisterBenchmark("Ratios/sweep_by_offset", InterleavedSweepByOffset)
            ->Arg(n)
            ->Iterations(iterations)
            ->UseRealTime();

    for (bool f32 : {false, true})
        for (int n : {10000, 100000})
            benchmark::RegisterBenchmark(
                f32 ? "Output/trajectory_float32" : "Output/trajectory_double",
                [f32](benchmark::State& st) { OutputFrames(st, f32); })
                ->Arg(n)
                ->UseRealTime();

    benchmark::RegisterBenchmark("SingleRun_table1", SingleRun_table1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark("GroupRun_table1", GroupRun_table1)
        ->ArgName("timing")
        ->Arg(0)
        ->Arg(1)
        ->Arg(2)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
}

const bool kRegistered = (register_all(), true);

}  // namespace

}  // namespace bedload::bench

// The engine's ratios measured interleaved (`Ratios/...`), and the bare kernel they are
// measured against (`Kernel/bare_rk4`); bench_step.cpp lists every row.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <vector>

#include "bench/bare_kernel.hpp"
#include "core/simd_math.hpp"

namespace bedload::bench {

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
// parallel stages, the contacts' lanes), the bare kernel's none: when the round trip is
// long, the engine's two threads gain less over one than the bare kernel's do
// (docs/bench.md has figures). NaN without two threads.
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

// One optimisation as one measurement: two engines of variant v from the same start, A
// with the optimisation and B without it (`without` switches it off), step in alternating
// blocks of `block` steps, on `threads` threads. Their runs must stay bitwise the same; the
// benchmark fails if not. Counters (named by `names`): B's time over A's, A's and B's
// particle-steps per second; `extra(state, a)` adds A's own.
struct SwitchCounters {
    const char *ratio, *with_per_s, *without_per_s;
};
template <class Without, class Extra>
void interleaved_switch(benchmark::State& state, const Variant& v, int block,
                        const SwitchCounters& names, Without&& without, Extra&& extra,
                        int threads = 1) {
    const int n = int(state.range(0));
    spun_cache().reset();  // two engines of their own; no third one alive
    const Threads scope(threads);
    const std::unique_ptr<Spun> systems[2] = {fresh(v, n), fresh(v, n)};
    ContactOptions options;
    without(options);
    systems[1]->engine->scheduler().set_options(options);
    for (const auto& sp : systems) spin_up(*sp);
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
        state.SkipWithError("the optimisation changed the run");
        return;
    }
    const double steps = double(state.iterations()) * block * n;
    common_counters(state, n, systems[0]->engine->dt());
    state.counters["threads"] = threads;
    state.counters[names.with_per_s] = steps / seconds[0];
    state.counters[names.without_per_s] = steps / seconds[1];
    state.counters[names.ratio] = seconds[1] / seconds[0];
    extra(state, *systems[0]);
}

// The pair sweep by offset (pair_sweep.cpp) in the dense flow: by offset, and one place
// at a time, in blocks of 10 steps.
void InterleavedSweepByOffset(benchmark::State& state) {
    interleaved_switch(
        state, Variant{"dense", CollisionTiming::paper, true}, 10,
        {"by_offset_to_by_place", "by_offset_per_s", "by_place_per_s"},
        [](ContactOptions& o) { o.sweep_by_offset = false; },
        [](benchmark::State& st, const Spun& a) {
            st.counters["chunks_by_offset_per_step"] =
                double(a.engine->contacts().diagnostics().chunks_swept_by_offset) / double(a.step);
        });
}

// Tile fusion (contact_tiles.cpp) at table 1's density: the contacts fused into the
// integrator's pass, and after it, in blocks of 5 steps.
void InterleavedTileFusion(benchmark::State& state) {
    interleaved_switch(
        state, Variant{"full_physics"}, 5, {"fused_to_unfused", "fused_per_s", "unfused_per_s"},
        [](ContactOptions& o) { o.tile_fusion = false; },
        [](benchmark::State& st, const Spun& a) {
            st.counters["fused_steps"] =
                double(a.engine->contacts().diagnostics().fused_steps) / double(a.step);
        });
}

}  // namespace bedload::bench

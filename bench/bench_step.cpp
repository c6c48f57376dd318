// Engine benchmarks at scale (`make bench`, issue "performance at scale"). Items per second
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
#include <malloc.h>
#include <unistd.h>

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
#include "engine/rng.hpp"
#include "engine/run_file.hpp"
#include "core/simd_math.hpp"
#include "engine/simulation.hpp"
#include "tests/fixtures/table1_group.hpp"

#include <omp.h>

using namespace bedload;

namespace {

using fixture::kDenseFactor;
using fixture::kTable1Density;
constexpr double kD = fixture::kGrainDiameter;
constexpr std::uint64_t kSpinUpSteps = 50;     // 0.1 s at dt = 0.002 s, before any timing
// A variant whose first step, extrapolated from the two smaller N measured before it, would
// take longer than this is skipped with a message (e.g. an O(N^2) sort of an unsorted start).
constexpr double kFirstStepBudget = 30;  // [s]
constexpr std::uint64_t kSeed = 9;

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

int cores() {
    return omp_get_num_procs();
}

// Sets the OpenMP thread count for a scope.
struct Threads {
    int saved = omp_get_max_threads();
    explicit Threads(int n) {
        omp_set_num_threads(n);
    }
    ~Threads() {
        omp_set_num_threads(saved);
    }
};

// ---- Scenes and initial states

struct Variant {
    std::string family;  // Step/<family>
    CollisionTiming timing = CollisionTiming::paper;
    bool dense = false, shuffled = false, all_pairs = false;
    // The engine setup (not the name): variants with equal keys share a spun-up engine.
    std::string key(int n) const {
        return fmt::format("{}/{}/{}/{}/{}", int(timing), dense, shuffled, all_pairs, n);
    }
    double density() const { return kTable1Density * (dense ? kDenseFactor : 1.0); }
};

// The table-1 group of N particles, or the dense flow (tests/fixtures/table1_group.hpp).
Scene group_scene(int n, const Variant& v) {
    Scene s = v.dense ? fixture::dense_group(n, v.timing) : fixture::table1_group(n, v.timing);
    s.name = "bench-" + v.family;
    return s;
}

// Layers of grains stacked 1.2 d apart when one row along x would put centres closer than
// 1.2 d; one layer otherwise (table 1: 26 mm between centres), at random heights.
int layers_for(double density) {
    return std::max(1, int(std::ceil(density * 1.2 * kD)));
}

// The initial state of x slot k (of n, in x order): saltating, no overlaps.
InitialState slot_state(std::size_t k, std::size_t n, double length, int layers) {
    const std::size_t columns = (n + std::size_t(layers) - 1) / std::size_t(layers);
    const std::size_t col = k / std::size_t(layers), layer = k % std::size_t(layers);
    const double x = length * (double(col) + 0.5) / double(columns);
    return fixture::saltating_start(kSeed, k, x, layers, int(layer));
}

// Which x slot each particle index takes: the identity, or a deterministic shuffle
// (Fisher-Yates), so that index order and x order are unrelated.
std::vector<std::uint32_t> slots(std::size_t n, bool shuffled) {
    std::vector<std::uint32_t> p(n);
    std::iota(p.begin(), p.end(), 0u);
    if (shuffled)
        for (std::size_t i = n - 1; i > 0; --i) {
            const auto j =
                std::size_t(random_at(kSeed + 1, StreamDomain::placement, 0, i) * double(i + 1));
            std::swap(p[i], p[std::min(j, i)]);
        }
    return p;
}

void load(ParticleArrays& st, const Scene& s, const Variant& v,
          const std::vector<std::uint32_t>& slot) {
    const std::size_t n = st.size();
    const int layers = layers_for(v.density());
    for (std::size_t i = 0; i < n; ++i)
        fixture::place(st, i, slot_state(slot[i], n, *s.domain.length, layers));
}

// ---- Spun-up engines, shared by benchmarks of the same setup (one kept at a time)

struct Spun {
    std::string key;
    Scene scene;
    std::unique_ptr<Engine> engine;
    std::uint64_t step = 0;
    double first_step_s = 0;
};

std::unique_ptr<Spun>& spun_cache() {
    static std::unique_ptr<Spun> cache;
    return cache;
}

// First-step wall times by family, in the order measured, for kFirstStepBudget.
std::map<std::string, std::vector<std::pair<int, double>>>& first_steps() {
    static std::map<std::string, std::vector<std::pair<int, double>>> m;
    return m;
}

// The predicted first-step time at n from the last two measured (the exponent clamped to
// [1, 2]; with one point, 2): negative when there is nothing to extrapolate from.
double predicted_first_step(const std::string& family, int n) {
    const auto& v = first_steps()[family];
    if (v.empty()) return -1;
    const auto [n2, t2] = v.back();
    double p = 2;
    if (v.size() >= 2) {
        const auto [n1, t1] = v[v.size() - 2];
        if (n2 > n1 && t1 > 0 && t2 > 0) p = std::log(t2 / t1) / std::log(double(n2) / n1);
    }
    return t2 * std::pow(double(n) / n2, std::clamp(p, 1.0, 2.0));
}

// A new engine for variant v at n with its initial state (all pairs: none yet, it takes
// the sweep's spun-up state).
std::unique_ptr<Spun> fresh(const Variant& v, int n) {
    auto sp = std::make_unique<Spun>();
    sp->key = v.key(n);
    sp->scene = group_scene(n, v);
    sp->engine = std::make_unique<Engine>(sp->scene, StreamDomain::particle, std::size_t(n),
                                          *sp->scene.domain.length, v.all_pairs);
    if (!v.all_pairs) load(sp->engine->state(), sp->scene, v, slots(std::size_t(n), v.shuffled));
    return sp;
}

// Steps sp on all cores up to kSpinUpSteps, untimed but for its first step.
void spin_up(Spun& sp) {
    const Threads all(cores());
    const auto t0 = Clock::now();
    sp.engine->step(sp.step++, false);
    sp.first_step_s = seconds_since(t0);
    while (sp.step < kSpinUpSteps) sp.engine->step(sp.step++, false);
}

// The engine for variant v at n, spun up kSpinUpSteps on all cores; nullptr (and the
// benchmark skipped) when its first step is predicted to exceed the budget.
Spun* spun(const Variant& v, int n, benchmark::State& state) {
    auto& cache = spun_cache();
    if (cache && cache->key == v.key(n)) return cache.get();
    const double predicted = predicted_first_step(v.family, n);
    if (predicted > kFirstStepBudget) {
        const auto [n0, t0] = first_steps()[v.family].back();
        state.SkipWithError(fmt::format("the first step took {:.3g} s at N = {}, so "
                                        "about {:.0f} s is expected at N = {} (budget {} s)",
                                        t0, n0, predicted, n, kFirstStepBudget)
                                .c_str());
        return nullptr;
    }
    auto sp = fresh(v, n);
    if (v.all_pairs) {
        // All pairs costs O(N^2) a step: it starts from the sweep's spun-up state instead
        // of spinning up itself (the same physics, and the same state the sweep measures).
        Variant sweep = v;
        sweep.all_pairs = false;
        sweep.family += "/spin-up";
        const Spun* base = spun(sweep, n, state);
        if (!base) return nullptr;
        sp->engine->state() = base->engine->state();
        sp->step = base->step;
    }
    cache.reset();
    spin_up(*sp);
    first_steps()[v.family].push_back({n, sp->first_step_s});
    cache = std::move(sp);
    return cache.get();
}

void common_counters(benchmark::State& state, int n, double dt) {
    state.counters["N"] = n;
    state.counters["dt_s"] = dt;
}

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

// ---- The bare kernel: RK4 with log-law drag and gravity, structure of arrays, no contacts.
// Same equations as engine/forces.hpp and core/flow.hpp: a = k (U(y) - u, -v) - (0, g'),
// k = a|w| + b, U(y) = (u*/kappa) ln(30 (y - y0)/ks), 0 where 30 (y - y0)/ks <= 1: written as
// ln(max(arg, 1)) so that the loop has no branch and calls the vector log.
// Like the engine's kernel it reads the start-of-step state and writes the end-of-step
// arrays, and every step starts from the same saltating states. (Advancing in place with no
// bed, the grains would fall for ever and u decay into subnormals, which cost ~4x here.)
struct BareKernel {
    std::vector<double> x, y, u, v, x_end, y_end, u_end, v_end;
    double dt, quad, lin, grav, uk, y0, c30;

    explicit BareKernel(int n) {
        Scene s;
        const Physics p(s);
        dt = s.numerics.dt;
        quad = p.drag_quadratic;
        lin = p.drag_linear;
        grav = p.reduced_gravity;
        uk = p.flow.u_star / p.flow.kappa;
        y0 = p.flow.origin;
        c30 = 30.0 / p.flow.roughness;
        const auto nn = std::size_t(n);
        for (auto* a : {&x, &y, &u, &v, &x_end, &y_end, &u_end, &v_end}) a->resize(nn);
        for (std::size_t i = 0; i < nn; ++i) {
            const InitialState st = slot_state(i, nn, n / kTable1Density, 1);
            x[i] = st.x, y[i] = st.y, u[i] = st.u, v[i] = st.v;
        }
    }

    void step() { step_range(0, x.size()); }  // one thread: the baseline of every ratio

    // Split between the threads of a team (the interleaved ratios' two-thread baseline).
    void step_on_all_threads() {
        const std::size_t n = x.size();
#pragma omp parallel
        {
            const auto t = std::size_t(thread_id()), threads = std::size_t(team_size());
            // Whole vectors to each thread, as the engine's chunks are.
            const auto split = [&](std::size_t k) {
                return std::min(n, (k * n / threads + kSimdLanes - 1) / kSimdLanes * kSimdLanes);
            };
            step_range(split(t), split(t + 1));
        }
    }

    void step_range(std::size_t first, std::size_t last) {
        const double* __restrict px = x.data();
        const double* __restrict py = y.data();
        const double* __restrict pu = u.data();
        const double* __restrict pv = v.data();
        double* __restrict qx = x_end.data();
        double* __restrict qy = y_end.data();
        double* __restrict qu = u_end.data();
        double* __restrict qv = v_end.data();
        const double h = dt, h2 = 0.5 * dt, h6 = dt / 6.0;
        const double a = quad, b = lin, g = grav, k_u = uk, o = y0, c = c30;
#pragma omp simd
        for (std::size_t i = first; i < last; ++i) {
            const auto accel = [&](double yy, double uu, double vv, double& ax, double& ay) {
                const double U = k_u * log(std::max(c * (yy - o), 1.0));
                const double wx = U - uu, wy = -vv;
                const double k = a * std::sqrt(wx * wx + wy * wy) + b;
                ax = k * wx;
                ay = k * wy - g;
            };
            const double y1 = py[i], u1 = pu[i], v1 = pv[i];
            double ax1, ay1, ax2, ay2, ax3, ay3, ax4, ay4;
            accel(y1, u1, v1, ax1, ay1);
            const double u2 = u1 + h2 * ax1, v2 = v1 + h2 * ay1;
            accel(y1 + h2 * v1, u2, v2, ax2, ay2);
            const double u3 = u1 + h2 * ax2, v3 = v1 + h2 * ay2;
            accel(y1 + h2 * v2, u3, v3, ax3, ay3);
            const double u4 = u1 + h * ax3, v4 = v1 + h * ay3;
            accel(y1 + h * v3, u4, v4, ax4, ay4);
            qx[i] = px[i] + h6 * (u1 + 2.0 * u2 + 2.0 * u3 + u4);
            qy[i] = y1 + h6 * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
            qu[i] = u1 + h6 * (ax1 + 2.0 * ax2 + 2.0 * ax3 + ax4);
            qv[i] = v1 + h6 * (ay1 + 2.0 * ay2 + 2.0 * ay3 + ay4);
        }
    }
};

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
// parallel stages, the contacts' lanes), the bare kernel's none. In session 12 the
// round trip read 64-120 ns in some minutes and 390-495 ns in others, and two threads
// over one at N = 1e5 read up to 1.9 in the first and 1.24-1.6 in the second, while the
// bare kernel kept 1.9-2.0 (docs/bench.md). NaN without two threads.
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

// ---- Memory: resident bytes per particle of an engine, after its spin-up and its steps.

double resident_bytes() {
    std::ifstream in("/proc/self/statm");
    double size = 0, resident = 0;
    in >> size >> resident;
    return resident * double(sysconf(_SC_PAGESIZE));
}

double heap_bytes() {
    const struct mallinfo2 mi = mallinfo2();
    return double(mi.uordblks + mi.hblkhd);
}

void MemoryFullPhysics(benchmark::State& state) {
    const int n = int(state.range(0));
    spun_cache().reset();  // no other engine alive, and its pages given back
    const Variant v{"full_physics"};
    const Scene s = group_scene(n, v);
    const auto slot = slots(std::size_t(n), false);
    malloc_trim(0);
    const double rss0 = resident_bytes(), heap0 = heap_bytes();
    double rss = 0, heap = 0;
    {
        const Threads one(1);
        Engine e(s, StreamDomain::particle, std::size_t(n), *s.domain.length);
        load(e.state(), s, v, slot);
        std::uint64_t k = 0;
        for (; k < kSpinUpSteps; ++k) e.step(k, false);
        rss = resident_bytes(), heap = heap_bytes();
        for (auto _ : state) e.step(k++, true);
        rss = std::max(rss, resident_bytes()), heap = std::max(heap, heap_bytes());
        common_counters(state, n, e.dt());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * n);
    state.counters["threads"] = 1;
    state.counters["bytes_per_particle"] = (rss - rss0) / n;
    state.counters["heap_bytes_per_particle"] = (heap - heap0) / n;
}

// ---- Trajectory output: frames written by RunFileWriter into a temporary directory.

constexpr int kFramesPerBlock = 10;

// kFramesPerBlock frames of a spun-up full_physics group, output_stride steps apart.
struct Frames {
    Scene scene;
    std::unique_ptr<Engine> engine;
    std::vector<ParticleArrays> frames;
    std::uint64_t steps = 0;
};

const Frames& frames_for(int n) {
    static std::map<int, std::unique_ptr<Frames>> cache;
    auto& f = cache[n];
    if (f) return *f;
    f = std::make_unique<Frames>();
    const Variant v{"full_physics"};
    f->scene = group_scene(n, v);
    f->engine = std::make_unique<Engine>(f->scene, StreamDomain::particle, std::size_t(n),
                                         *f->scene.domain.length);
    load(f->engine->state(), f->scene, v, slots(std::size_t(n), false));
    const Threads all(cores());
    for (; f->steps < kSpinUpSteps; ++f->steps) f->engine->step(f->steps, false);
    for (int k = 0; k < kFramesPerBlock; ++k) {
        for (int j = 0; j < f->scene.run.output_stride; ++j) f->engine->step(f->steps++, true);
        f->frames.push_back(f->engine->state());
    }
    return *f;
}

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        std::string t = (std::filesystem::temp_directory_path() / "bedload-bench-XXXXXX").string();
        if (!mkdtemp(t.data())) throw std::runtime_error("mkdtemp failed");
        path = t;
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
};

// One iteration: kFramesPerBlock frames, then the flush that writes them (chunked,
// compressed). Items = particle-frames; s_per_frame and bytes_per_frame are the figures.
void OutputFrames(benchmark::State& state, bool float32) {
    const int n = int(state.range(0));
    const Frames& fr = frames_for(n);
    Scene sc = fr.scene;
    sc.output.float32 = float32;
    const Derived derived = derive(sc);
    const TempDir dir;
    RunFileWriter w((dir.path / "run.h5").string());
    w.begin(sc, std::size_t(n), sc.domain.length, nullptr, derived);
    w.block(fr.engine->statistics(), fr.steps);
    const auto size0 = std::filesystem::file_size(w.part_path());
    double t = 0;
    std::uint64_t frames = 0;
    for (auto _ : state) {
        for (const auto& f : fr.frames) {
            w.frame(t, f);
            t += sc.run.output_stride * sc.numerics.dt;
        }
        // Written out at each iteration: block() writes at most once a second, and left to
        // it the frames stayed in the buffers past the timed loop (0 bytes written, and a
        // tenth of the time, in some runs).
        w.flush();
        frames += fr.frames.size();
    }
    const auto size1 = std::filesystem::file_size(w.part_path());
    state.SetItemsProcessed(std::int64_t(frames) * n);
    common_counters(state, n, sc.numerics.dt);
    state.counters["s_per_frame"] = benchmark::Counter(
        double(frames), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["bytes_per_frame"] =
        double(size1 - size0) / double(std::max<std::uint64_t>(frames, 1));
    state.counters["raw_bytes_per_frame"] = 8.0 + 4.0 * n * (float32 ? 4 : 8);
    state.counters["output_stride_steps"] = sc.run.output_stride;
}

// ---- The table-1 runs to convergence (target: the group run in under 1 s).

Scene table1_single() {
    Scene s;
    s.effects = Effects{};
    s.run.t_end = 600;
    s.run.spin_up = 2;
    s.run.min_blocks = 5;
    return s;
}

Scene table1_group() {
    Scene s = table1_single();
    s.mode = Mode::group;
    s.name = "table1-group";
    s.flow.tau_star = 0.16;
    s.effects.particle_collisions = s.effects.periodic_x = true;
    s.run.spin_up = 5;
    s.run.prerun_t_end = 600;
    return s;
}

void SingleRun_table1(benchmark::State& state) {
    const Threads one(1);
    const Scene s = table1_single();
    std::uint64_t steps = 0;
    for (auto _ : state) {
        const RunOutcome out = simulate(s, nullptr);
        steps += out.steps;
        state.counters["simulated_s"] = out.simulated;
    }
    state.SetItemsProcessed(std::int64_t(steps));
}

// Pre-run included; timing 0, 1, 2 = paper, ordered, dense.
void GroupRun_table1(benchmark::State& state) {
    const Threads one(1);
    Scene s = table1_group();
    s.numerics.collision_timing = CollisionTiming(state.range(0));
    std::uint64_t particle_steps = 0;
    for (auto _ : state) {
        const RunOutcome out = simulate(s, nullptr);
        particle_steps += out.steps * out.n;
        state.counters["N"] = double(out.n);
        state.counters["simulated_s"] = out.simulated;
        state.counters["converged"] = out.converged;
    }
    state.SetItemsProcessed(std::int64_t(particle_steps));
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
    // (about 30 % at N = 1e5 here): `make bench` binds the threads to cores.
    const char* bind = std::getenv("OMP_PROC_BIND");
    const char* places = std::getenv("OMP_PLACES");
    benchmark::AddCustomContext("omp_proc_bind", bind ? bind : "(unset)");
    benchmark::AddCustomContext("omp_places", places ? places : "(unset)");
    benchmark::AddCustomContext("lammps_anchor_particle_steps_per_s",
                                "16.6e6 (quoted from the issue, one core; not measured)");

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
    // grows faster than N there shows here first (no target: the is for table 1).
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

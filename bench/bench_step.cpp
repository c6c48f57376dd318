// Engine benchmarks: items per second = particle-steps per second.
// Machine, N and dt are in each benchmark's name and counters.
#include <benchmark/benchmark.h>

#include "engine/simulation.hpp"

using namespace bedload;

namespace {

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

// The table-1 single-particle run to convergence (seconds, not minutes).
void SingleRun_table1(benchmark::State& state) {
    const Scene s = table1_single();
    std::uint64_t steps = 0;
    for (auto _ : state) {
        const RunOutcome out = simulate(s, nullptr);
        steps += out.steps;
        state.counters["simulated_s"] = out.simulated;
    }
    state.SetItemsProcessed(std::int64_t(steps));
}
BENCHMARK(SingleRun_table1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The table-1 group run to convergence, pre-run included.
void GroupRun_table1(benchmark::State& state) {
    Scene s = table1_group();
    s.numerics.collision_timing = CollisionTiming(state.range(0));
    std::uint64_t particle_steps = 0;
    for (auto _ : state) {
        const RunOutcome out = simulate(s, nullptr);
        particle_steps += out.steps * out.n;
        state.counters["N"] = double(out.n);
        state.counters["simulated_s"] = out.simulated;
    }
    state.SetItemsProcessed(std::int64_t(particle_steps));
}
BENCHMARK(GroupRun_table1)
    ->ArgName("timing")
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A group at the table-1 density (8 particles per 0.21 m) scaled to N, started from
// saltating states; steps after a 100-step spin-up. Arg 1 = 1 for the all-pairs oracle.
Scene scaled_group(int n, double density_per_m, CollisionTiming timing) {
    Scene s = table1_group();
    s.numerics.collision_timing = timing;
    const double length = n / density_per_m;
    s.domain.length = length;
    s.particles.count = n;
    std::uint64_t draws = 0;
    Stream rng{9, StreamDomain::placement, 0, &draws};
    for (int i = 0; i < n; ++i)
        s.particles.initial.push_back({length * (i + 0.5) / n, 0.004 * rng.uniform(0.6, 6.0),
                                       rng.uniform(0.5, 1.1), rng.uniform(-0.3, 0.3)});
    return s;
}

void StepOrdered(benchmark::State& state) {
    const int n = int(state.range(0));
    const bool all_pairs = state.range(1) != 0;
    const Scene s = scaled_group(n, 8 / 0.21, CollisionTiming::ordered);
    Engine e(s, StreamDomain::particle, std::size_t(n), *s.domain.length, all_pairs);
    for (int i = 0; i < n; ++i) {
        e.state().x[std::size_t(i)] = s.particles.initial[std::size_t(i)].x;
        e.state().y[std::size_t(i)] = s.particles.initial[std::size_t(i)].y;
        e.state().u[std::size_t(i)] = s.particles.initial[std::size_t(i)].u;
        e.state().v[std::size_t(i)] = s.particles.initial[std::size_t(i)].v;
    }
    std::uint64_t k = 0;
    for (; k < 100; ++k) e.step(k, false);
    for (auto _ : state) e.step(k++, true);
    state.SetItemsProcessed(std::int64_t(state.iterations()) * n);
    state.counters["N"] = n;
    state.counters["dt_s"] = s.numerics.dt;
    state.counters["collisions_per_step"] =
        benchmark::Counter(double(e.contacts().counters().particle_collisions) / double(k),
                           benchmark::Counter::kDefaults);
}
BENCHMARK(StepOrdered)
    ->ArgNames({"N", "all_pairs"})
    ->Args({10, 0})
    ->Args({10, 1})
    ->Args({100, 0})
    ->Args({100, 1})
    ->Args({1000, 0})
    ->Args({1000, 1})
    ->Args({10000, 0})
    ->Args({10000, 1})
    ->Args({100000, 0})
    ->UseRealTime();

}  // namespace

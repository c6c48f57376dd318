// Engine benchmarks: items per second = particle-steps per second.
#include <benchmark/benchmark.h>

#include "engine/simulation.hpp"

using namespace bedload;

namespace {

// The table-1 single-particle run to convergence (issue: seconds, not minutes).
void SingleRun_table1(benchmark::State& state) {
    Scene s;
    s.effects = Effects{};
    s.run.t_end = 600;
    s.run.spin_up = 2;
    s.run.min_blocks = 5;
    std::uint64_t steps = 0;
    for (auto _ : state) {
        const RunOutcome out = simulate(s, nullptr);
        steps += out.steps;
        benchmark::DoNotOptimize(out.simulated);
    }
    state.SetItemsProcessed(std::int64_t(steps));
}
BENCHMARK(SingleRun_table1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

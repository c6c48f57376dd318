// Effects benchmark: what each effect costs, and that a disabled
// effect costs nothing. Items per second = particle-steps per second.
//  - Kernel/<forces>/{templated,handwritten}/N: the force-and-RK4 kernel the engine
//    selects for an effect set, side by side with a hand-written kernel of a build that
//    never had the missing effects. Equal speed within noise = "off costs nothing".
//  - Effects/<variant>/N: one whole engine step (forces, integration, bed and pair
//    contacts, boundaries, statistics) on one thread with all of table 1's effects
//    (full_physics), with one of them off (no_<effect>), or with an extension on
//    (with_<effect>). A force's cost is its on/off ratio; switching a force off also
//    changes the motion (no gravity: no bed contacts), which the Kernel pairs factor out.
//    (Step/full_physics/N in bench_step.cpp is the same step at every N.)
#include <benchmark/benchmark.h>
#include <omp.h>

#include <functional>
#include <string>

#include "bench/handwritten_kernels.hpp"
#include "engine/integrator.hpp"
#include "engine/rng.hpp"
#include "engine/simulation.hpp"
#include "tests/fixtures/table1_group.hpp"

using namespace bedload;

namespace {

// The table-1 group of N particles (tests/fixtures/table1_group.hpp), saltating starts
// evenly spaced in x.
Scene group_of(int n) {
    Scene s = fixture::table1_group(n);
    const double length = *s.domain.length;
    for (int i = 0; i < n; ++i)
        s.particles.initial.push_back(
            fixture::saltating_start(11, std::uint64_t(i), length * (i + 0.5) / n));
    return s;
}

void load(Engine& e, const Scene& s) {
    auto& st = e.state();
    for (std::size_t i = 0; i < s.particles.initial.size(); ++i) {
        st.x[i] = s.particles.initial[i].x;
        st.y[i] = s.particles.initial[i].y;
        st.u[i] = s.particles.initial[i].u;
        st.v[i] = s.particles.initial[i].v;
    }
}

// Every benchmark here runs on one thread: the engine's kernel would otherwise spread
// over OpenMP threads for large N, and the comparison is of the code.
struct OneThread {
    int saved = omp_get_max_threads();
    OneThread() { omp_set_num_threads(1); }
    ~OneThread() { omp_set_num_threads(saved); }
};

void step_benchmark(benchmark::State& state, const std::function<void(Effects&)>& change) {
    const OneThread one;
    const int n = int(state.range(0));
    Scene s = group_of(n);
    change(s.effects);
    Engine e(s, StreamDomain::particle, std::size_t(n), *s.domain.length);
    load(e, s);
    std::uint64_t k = 0;
    for (; k < 50; ++k) e.step(k, false);
    for (auto _ : state) e.step(k++, true);
    state.SetItemsProcessed(std::int64_t(state.iterations()) * n);
    state.counters["N"] = n;
    state.counters["dt_s"] = s.numerics.dt;
}

// The state the kernels advance: the first step's start of the table-1 group.
ParticleArrays kernel_state(int n) {
    const Scene s = group_of(n);
    ParticleArrays st;
    st.resize(std::size_t(n));
    for (std::size_t i = 0; i < std::size_t(n); ++i) {
        st.x[i] = s.particles.initial[i].x;
        st.y[i] = s.particles.initial[i].y;
        st.u[i] = s.particles.initial[i].u;
        st.v[i] = s.particles.initial[i].v;
    }
    return st;
}

Scene forces_scene(bool drag, bool gravity) {
    Scene s;
    s.effects.drag = drag;
    s.effects.gravity = gravity;
    return s;
}

void templated_kernel(benchmark::State& state, bool drag, bool gravity) {
    const OneThread one;
    const int n = int(state.range(0));
    const Scene s = forces_scene(drag, gravity);
    const Physics p(s);
    const Dynamics dyn = select_dynamics(s);
    ParticleArrays st = kernel_state(n);
    for (auto _ : state) {
        dyn.advance(p, dyn.rk45, st, s.numerics.dt);
        benchmark::DoNotOptimize(st.x_end.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * n);
    state.counters["N"] = n;
}

template <class Accel>
void handwritten_kernel(benchmark::State& state, bool drag, bool gravity) {
    const OneThread one;
    const int n = int(state.range(0));
    const Scene s = forces_scene(drag, gravity);
    const Physics p(s);
    const Accel accel{p};
    ParticleArrays st = kernel_state(n);
    for (auto _ : state) {
        handwritten::advance_rk4(accel, st, s.numerics.dt);
        benchmark::DoNotOptimize(st.x_end.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * n);
    state.counters["N"] = n;
}

void register_all() {
    constexpr int kKernelN = 100000, kStepN = 10000;
    // Pairs, side by side: each templated kernel next to the build that never had the rest.
    struct Forces {
        const char* name;
        bool drag, gravity;
        void (*hand)(benchmark::State&, bool, bool);
    };
    const Forces forces[] = {
        {"drag_gravity", true, true, &handwritten_kernel<handwritten::DragGravity>},
        {"drag_only", true, false, &handwritten_kernel<handwritten::DragOnly>},
        {"gravity_only", false, true, &handwritten_kernel<handwritten::GravityOnly>},
    };
    for (const auto& f : forces) {
        const bool drag = f.drag, gravity = f.gravity;
        benchmark::RegisterBenchmark(
            (std::string("Kernel/") + f.name + "/templated").c_str(),
            [drag, gravity](benchmark::State& st) { templated_kernel(st, drag, gravity); })
            ->Arg(kKernelN)
            ->UseRealTime();
        auto* hand = f.hand;
        benchmark::RegisterBenchmark(
            (std::string("Kernel/") + f.name + "/handwritten").c_str(),
            [hand, drag, gravity](benchmark::State& st) { hand(st, drag, gravity); })
            ->Arg(kKernelN)
            ->UseRealTime();
    }
    // Whole steps: table 1's effects, each switched off in turn, and the two extensions on.
    struct Variant {
        const char* name;
        std::function<void(Effects&)> change;
    };
    const Variant variants[] = {
        {"full_physics", [](Effects&) {}},
        {"no_drag", [](Effects& e) { e.drag = false; }},
        {"no_added_mass", [](Effects& e) { e.added_mass = false; }},
        {"no_gravity", [](Effects& e) { e.gravity = false; }},
        {"no_bed_rebound", [](Effects& e) { e.bed_rebound = e.stopping = false; }},
        {"no_stopping", [](Effects& e) { e.stopping = false; }},
        {"no_particle_collisions", [](Effects& e) { e.particle_collisions = false; }},
        {"no_periodic_x", [](Effects& e) { e.periodic_x = false; }},
        {"with_lift", [](Effects& e) { e.lift = true; }},
        {"with_turbulence", [](Effects& e) { e.turbulence = true; }},
    };
    for (const auto& v : variants) {
        auto change = v.change;
        benchmark::RegisterBenchmark((std::string("Effects/") + v.name).c_str(),
                                     [change](benchmark::State& st) { step_benchmark(st, change); })
            ->Arg(kStepN)
            ->UseRealTime();
    }
}

const bool kRegistered = (register_all(), true);

}  // namespace

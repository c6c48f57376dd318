#include "engine/simulation.hpp"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>

#include "engine/parallel.hpp"
#include "engine/run_file.hpp"
#include "engine/turbulence.hpp"

namespace bedload {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct StepPlan {
    std::uint64_t spin_up, block, total;
    StepPlan(const Scene& s, double t_end) {
        const double dt = s.numerics.dt;
        spin_up = std::uint64_t(std::llround(s.run.spin_up / dt));
        block = std::max<std::uint64_t>(1, std::uint64_t(std::llround(s.run.block / dt)));
        total = std::max<std::uint64_t>(1, std::uint64_t(std::llround(t_end / dt)));
    }
    bool block_ends(std::uint64_t done) const {
        return done > spin_up && (done - spin_up) % block == 0;
    }
};

void check_interrupt(const RunControl& control) {
    if (control.interrupt && control.interrupt->load())
        throw Interrupted("interrupted by a signal");
}

}  // namespace

Engine::Engine(const Scene& scene, StreamDomain domain, std::size_t n, double length,
               bool all_pairs_broad_phase)
    : scene_(scene),
      physics_(scene),
      derived_(derive(scene)),
      periodic_{scene.mode == Mode::group && scene.effects.periodic_x, length},
      dynamics_(select_dynamics(scene)),
      scheduler_(scene, physics_, derived_, domain, all_pairs_broad_phase),
      stats_(scene, physics_.mass, n, length),
      domain_(domain),
      dt_(scene.numerics.dt) {
    state_.resize(n, scene.effects.turbulence, scene.numerics.integrator == IntegratorKind::rk45);
    scheduler_.set_periodic(periodic_);
    scheduler_.set_dynamics(dynamics_);
    events_.reserve(256 + n / 8);  // a step's events; see ContactScheduler::reserve
    scheduler_.reserve(n);
    const bool sorting_pays = n >= kStorageSortMin && scene.effects.particle_collisions;
    set_storage_sort_interval(sorting_pays ? kStorageSortInterval : 0);
}

void Engine::set_storage_sort_interval(std::uint32_t steps) {
    // The broad phase's order exists only with pair collisions.
    storage_sort_interval_ = scene_.effects.particle_collisions ? steps : 0;
    if (storage_sort_interval_ > 0) permutation_.reserve(state_.size());
}

void Engine::sort_storage() {
    const BroadPhase& broad = scheduler_.broad_phase();
    if (broad.size() != state_.size()) return;  // no step yet: sorted after the first
    const std::vector<std::uint32_t>& order = broad.order();
    state_.for_each_array([&](auto& a) { permutation_.apply(a, order); });
    stats_.for_each_particle_array([&](auto& a) { permutation_.apply(a, order); });
    for (std::size_t k = 0; k < state_.size(); ++k)
        state_.slot_of_id[std::size_t(state_.id[k])] = std::uint32_t(k);
    scheduler_.storage_sorted();
    steps_since_sort_ = 0;
    ++storage_sorts_;
}

void Engine::step(std::uint64_t step_index, bool counting) {
    const double t = double(step_index) * dt_;
    if (storage_sort_interval_ > 0 && ++steps_since_sort_ >= storage_sort_interval_) sort_storage();
    events_.clear();
    scheduler_.begin_step(state_, t, events_);

    auto t0 = Clock::now();
    if (scene_.effects.turbulence) update_turbulence(scene_, state_, dt_, domain_);  // flow
    const std::size_t lost = dynamics_.advance(physics_, dynamics_.rk45, state_, dt_);
    times_.forces_integration += seconds_since(t0);  // forces, integrator
    if (lost > 0) {
        nan_count_ += lost;
        diverged(t + dt_);
    }

    scheduler_.resolve(state_, t, dt_, events_);  // bed rebound and collisions

    t0 = Clock::now();
    stats_.on_events(events_, state_, counting);
    if (storage_sorts_ > 0)  // the events named particles by slot: name them by number
        for (Event& ev : events_) {
            ev.i = std::int32_t(state_.id[std::size_t(ev.i)]);
            if (ev.j >= 0) ev.j = std::int32_t(state_.id[std::size_t(ev.j)]);
        }
    end_of_step(counting);  // the bed patches left, boundaries, statistics of the state
    times_.statistics += seconds_since(t0);
    if (nan_count_ > 0) diverged(t + dt_);
}

void Engine::end_of_step(bool counting) {
    // Three stages, each its own function, over one chunk at a time: at N = 1e6 the
    // arrays are far out of cache, and three passes would read y three times.
    const std::size_t n = state_.size();
    stats_.begin_sample(n, counting);
    std::atomic<std::size_t> bad{0};
    for_chunks(n, [&](std::size_t first, std::size_t last) {
        scheduler_.leave_patches(state_, first, last);  // bed (spec 1.3)
        bad += apply_boundaries(first, last);           // periodic x (spec 1.5)
        stats_.sample_chunk(state_, first, last);       // statistics (spec 1.6)
    });
    nan_count_ += bad.load();
    stats_.end_sample(n, dt_);
}

std::size_t Engine::apply_boundaries(std::size_t first, std::size_t last) {
    // Periodic x (spec 1.5); returns the count of non-finite states. Almost no particle
    // crosses an end in a step: a vector pass counts the crossings and the non-finite
    // states, and only a chunk with a crossing is walked again to wrap it.
    double *x = state_.x.data(), *origin = state_.patch_origin.data();
    const double *y = state_.y.data(), *u = state_.u.data(), *v = state_.v.data();
    std::int64_t* wraps = state_.wraps.data();
    const double length = periodic_.length;
    const bool periodic = periodic_.enabled;
    // Counted in doubles: GCC 12 does not vectorise an integer sum here.
    double lost = 0.0, outside = 0.0;
#pragma omp simd reduction(+ : lost, outside)
    for (std::size_t i = first; i < last; ++i) {
        const double sum = x[i] + y[i] + u[i] + v[i];
        lost += sum - sum == 0.0 ? 0.0 : 1.0;  // inf or NaN somewhere
        outside += periodic && !(x[i] >= 0.0 && x[i] < length) ? 1.0 : 0.0;
    }
    if (outside > 0.0)
        for (std::size_t i = first; i < last; ++i)
            if (!(x[i] >= 0.0 && x[i] < length)) {
                const long long crossed = periodic_.wrap(x[i]);
                wraps[i] += crossed;
                origin[i] -= double(crossed) * length;
            }
    return std::size_t(lost);
}

void Engine::diverged(double t) const {
    const double ratio = dt_ / derived_.relaxation_time;
    throw std::runtime_error(fmt::format(
        "the integration diverged at t = {:.6g} s (dt/tau_p = {:.3g}, stiff drag); use "
        "numerics.integrator: exponential (stiff-safe) or rk45, or reduce numerics.dt below "
        "{:.3g} s",
        t, ratio, 2.0 * derived_.relaxation_time));
}

Prerun run_prerun(const Scene& scene, const RunControl& control) {
    const auto t0 = Clock::now();
    Scene single = scene;
    single.mode = Mode::single;
    single.effects.particle_collisions = false;
    single.effects.periodic_x = false;
    single.particles.initial.clear();
    Engine engine(single, StreamDomain::prerun, 1, 0.0);
    auto& s = engine.state();
    s.resting[0] = 1;  // starts as a pick-up from the bed
    s.y[0] = 0.5 * scene.sediment.diameter;

    Prerun out;
    const StepPlan plan(single, scene.run.prerun_t_end);
    constexpr std::size_t kMaxSamples = 200'000;
    constexpr std::uint64_t kSampleStride = 5;
    std::uint64_t done = 0;
    while (done < plan.total) {
        check_interrupt(control);
        const bool counting = done >= plan.spin_up;
        engine.step(done, counting);
        ++done;
        if (counting && done % kSampleStride == 0 && !s.resting[0] &&
            out.samples.size() < kMaxSamples)
            out.samples.push_back(InitialState{0.0, s.y[0], s.u[0], s.v[0]});
        if (plan.block_ends(done) && engine.statistics().end_block()) {
            out.converged = true;
            break;
        }
        if (control.progress && done % 1000 == 0)
            control.progress(double(done) / double(plan.total));
    }
    out.simulated = double(done) * single.numerics.dt;
    out.summary = engine.statistics().cumulative();
    out.mean_u = out.summary.mean_u;
    out.pdf_stderr = engine.statistics().pdf_stderr();
    out.u_over_ustar_stderr = engine.statistics().u_over_ustar_stderr();
    (void)t0;
    return out;
}

Scene resolve_scene(const Scene& scene, std::optional<Prerun>& prerun, const RunControl& control) {
    Scene eff = scene;
    if (scene.mode == Mode::single) {
        eff.particles.count = 1;
        return eff;
    }
    if (!scene.particles.initial.empty()) {
        eff.particles.count = int(scene.particles.initial.size());
        return eff;
    }
    prerun = run_prerun(scene, control);
    if (!(prerun->mean_u > 0.0) || prerun->samples.empty())
        throw InputError(
            fmt::format("the single-particle pre-run did not saltate (mean velocity {:.3g} m/s "
                        "after {:.3g} s); "
                        "the particle count from MPM needs a moving particle",
                        prerun->mean_u, prerun->simulated));
    const Derived der = derive(scene);
    const double d = scene.sediment.diameter;
    // Spec 1.6 step 2: N = q_B L / (A3 d^2 u_p), rounded; L adjusted so N is exact.
    const double per_length = der.mpm_rate / (kShape3 * d * d * prerun->mean_u);
    if (!scene.particles.count) {
        const double L0 = scene.domain.length.value_or(scene.domain.initial_length);
        eff.particles.count = std::max(1, int(std::lround(per_length * L0)));
    }
    if (!scene.domain.length) eff.domain.length = double(*eff.particles.count) / per_length;
    if (*eff.domain.length < 4 * d)
        throw InputError(
            fmt::format("the adjusted domain length {:.4g} m is shorter than 4 d; raise "
                        "domain.initial_length",
                        *eff.domain.length));
    return eff;
}

namespace {

void place_explicit(const Scene& sc, ParticleArrays& s, const PeriodicX& periodic) {
    const double d = sc.sediment.diameter;
    const auto& init = sc.particles.initial;
    for (std::size_t i = 0; i < init.size(); ++i) {
        s.x[i] = init[i].x;
        s.y[i] = init[i].y;
        s.u[i] = init[i].u;
        s.v[i] = init[i].v;
        s.wraps[i] = periodic.wrap(s.x[i]);
    }
    if (!sc.effects.particle_collisions) return;
    for (std::size_t i = 0; i < init.size(); ++i)
        for (std::size_t j = i + 1; j < init.size(); ++j) {
            const double dx = s.x[i] - s.x[j] - periodic.image_shift(s.x[i], s.x[j]);
            const double dy = s.y[i] - s.y[j];
            const double dist = std::sqrt(dx * dx + dy * dy);
            if (dist < d * (1.0 - 1e-9))
                throw InputError(
                    fmt::format("particles.initial: particles {} and {} overlap (centre distance "
                                "{:.4g} d < 1 d)",
                                i, j, dist / d));
        }
}

void place_from_prerun(const Scene& sc, const Prerun& pre, ParticleArrays& s, double length) {
    const std::size_t n = s.size();
    const double d = sc.sediment.diameter;
    const auto& samples = pre.samples;
    auto overlaps = [&](std::size_t i) {
        for (std::size_t j = i; j-- > 0;) {  // earlier particles lie to the left
            if (s.x[i] - s.x[j] >= d) break;
            if (std::hypot(s.x[i] - s.x[j], s.y[i] - s.y[j]) < d) return true;
        }
        for (std::size_t j = 0; j < i; ++j) {  // across the periodic boundary
            if (s.x[j] + length - s.x[i] >= d) break;
            if (std::hypot(s.x[j] + length - s.x[i], s.y[i] - s.y[j]) < d) return true;
        }
        return false;
    };
    for (std::size_t i = 0; i < n; ++i) {
        std::uint64_t draws = 0;
        Stream rng{sc.run.seed, StreamDomain::placement, i, &draws};
        bool placed = false;
        for (int attempt = 0; attempt < 1000 && !placed; ++attempt) {
            s.x[i] = length * (double(i) + rng.uniform()) / double(n);
            const auto k =
                std::min(samples.size() - 1, std::size_t(rng.uniform() * double(samples.size())));
            s.y[i] = samples[k].y;
            s.u[i] = samples[k].u;
            s.v[i] = samples[k].v;
            placed = !overlaps(i);
        }
        if (!placed)
            throw InputError(
                fmt::format("cannot place {} particles without overlap in L = {:.4g} m "
                            "(gave up at particle {}); lengthen the domain",
                            n, length, i));
    }
}

}  // namespace

RunOutcome simulate(const Scene& scene, RunFileWriter* writer, const RunControl& control) {
    const auto wall0 = Clock::now();
    RunOutcome out;
    std::optional<Prerun> prerun;
    auto tp = Clock::now();
    out.effective = resolve_scene(scene, prerun, control);
    const double prerun_seconds = seconds_since(tp);
    const Scene& sc = out.effective;
    out.prerun = prerun;
    out.n = std::size_t(*sc.particles.count);
    out.length = sc.mode == Mode::group ? sc.domain.length : std::nullopt;

    Engine engine(sc, StreamDomain::particle, out.n, out.length.value_or(0.0),
                  control.all_pairs_broad_phase);
    auto& s = engine.state();
    if (!sc.particles.initial.empty()) {
        place_explicit(sc, s, engine.periodic());
    } else if (sc.mode == Mode::single) {
        s.resting[0] = 1;  // a pick-up from the bed at x = 0
        s.y[0] = 0.5 * sc.sediment.diameter;
    } else {
        place_from_prerun(sc, *prerun, s, *out.length);
    }

    if (writer) writer->begin(sc, out.n, out.length, prerun ? &*prerun : nullptr, engine.derived());
    const StepPlan plan(sc, sc.run.t_end);
    std::uint64_t done = 0;
    auto finish = [&](bool complete) {
        out.steps = done;
        out.simulated = double(done) * sc.numerics.dt;
        out.counters = engine.contacts().counters();
        out.nan_count = engine.nan_count();
        out.times = engine.times();
        out.times.bed_contacts = engine.contacts().bed_seconds();
        out.times.pair_contacts = engine.contacts().pair_seconds();
        out.times.prerun = prerun_seconds;
        out.times.wall = seconds_since(wall0);
        out.complete = complete;
        if (writer) {
            const auto t0 = Clock::now();
            writer->finish(out, engine.statistics());
            out.times.output += seconds_since(t0);
        }
    };
    try {
        if (writer) writer->frame(0.0, s);
        while (done < plan.total) {
            check_interrupt(control);
            engine.step(done, done >= plan.spin_up);
            ++done;
            const double t = double(done) * sc.numerics.dt;
            if (writer) {
                const auto t0 = Clock::now();
                writer->events(engine.step_events());
                if (done % std::uint64_t(sc.run.output_stride) == 0) writer->frame(t, s);
                engine.times().output += seconds_since(t0);
            }
            if (plan.block_ends(done)) {
                const bool converged = engine.statistics().end_block();
                if (writer) {
                    const auto t0 = Clock::now();
                    writer->block(engine.statistics(), done);
                    engine.times().output += seconds_since(t0);
                }
                if (converged) {
                    out.converged = true;
                    break;
                }
            }
            if (control.progress && done % 500 == 0)
                control.progress(double(done) / double(plan.total));
        }
    } catch (const Interrupted&) {
        finish(false);  // status: interrupted
        throw;
    } catch (const std::exception& e) {
        if (writer) writer->set_failure(e.what());
        finish(false);
        throw;
    }
    finish(true);
    return out;
}

}  // namespace bedload

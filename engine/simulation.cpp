#include "engine/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <utility>

#include "core/pickup.hpp"
#include "engine/checkpoint.hpp"
#include "engine/output_writer.hpp"
#include "engine/parallel.hpp"
#include "engine/stopwatch.hpp"
#include "engine/turbulence.hpp"

namespace bedload {

namespace {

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

// The coupled column of a group run with the effect fluid_coupling, else nullptr.
std::unique_ptr<FluidCoupling> make_coupling(const Scene& scene, double length) {
    if (!scene.effects.fluid_coupling || scene.mode != Mode::group) return nullptr;
    return std::make_unique<FluidCoupling>(scene, Physics(scene), length);
}

// The model's constants; with a coupled column, the forces look U up in it.
Physics physics_of(const Scene& scene, const FluidCoupling* fluid) {
    Physics p(scene);
    if (fluid) p.column = fluid->flow();
    return p;
}

void check_interrupt(const RunControl& control) {
    if (control.interrupt && control.interrupt->load())
        throw Interrupted("interrupted by a signal");
}

}  // namespace

Engine::Engine(const Scene& scene, StreamDomain domain, std::size_t n, double length,
               bool all_pairs_broad_phase)
    : scene_(scene),
      fluid_(make_coupling(scene, length)),
      physics_(physics_of(scene, fluid_.get())),
      derived_(derive(scene)),
      periodic_{scene.mode == Mode::group && scene.effects.periodic_x, length},
      dynamics_(select_dynamics(scene)),
      scheduler_(scene, physics_, derived_, domain, all_pairs_broad_phase),
      stats_(scene, n, length),
      domain_(domain),
      dt_(scene.numerics.dt) {
    state_.resize(n, scene.effects.turbulence, scene.numerics.integrator == IntegratorKind::rk45);
    scheduler_.set_periodic(periodic_);
    scheduler_.set_dynamics(dynamics_);
    events_.reserve(256 + n / 8);  // a step's events; see ContactScheduler::reserve
    scheduler_.reserve(n);
    pass_seconds_.resize(std::size_t(max_threads()));
    const bool sorting_pays = n >= kStorageSortMin && scene.effects.particle_collisions;
    set_storage_sort_interval(sorting_pays ? kStorageSortInterval : 0);
}

void Engine::set_storage_sort_interval(std::uint32_t steps) {
    // The broad phase's order exists only with pair collisions.
    storage_sort_interval_ = scene_.effects.particle_collisions ? steps : 0;
}

void Engine::sort_storage() {
    const BroadPhase& broad = scheduler_.broad_phase();
    if (broad.size() != state_.size()) return;  // no step yet: sorted after the first
    const std::vector<std::uint32_t>& order = broad.order();
    // The end arrays are the buffer: the next integrator pass writes them whole.
    const SortScratch scratch = state_.end_arrays();
    state_.for_each_carried_array([&](auto& a) { permute(a, order, scratch); });
    stats_.for_each_particle_array([&](auto& a) { permute(a, order, scratch); });
    for (std::size_t k = 0; k < state_.size(); ++k)
        state_.slot_of_id[std::size_t(state_.id(k))] = std::uint32_t(k);
    scheduler_.storage_sorted();
    steps_since_sort_ = 0;
    ++storage_sorts_;
}

void Engine::start_pickup(double bed_shear_stress) {
    const std::size_t capacity = state_.size();
    pickup_.emplace(scene_, periodic_.length, bed_shear_stress, capacity);
    set_storage_sort_interval(0);  // a sort would move the slots under the pick-up's records
    state_.for_each_carried_array([](auto& a) { a.clear(); });
    for (auto* a : state_.end_arrays()) a->clear();
    stats_.for_each_particle_array([](auto& a) { a.clear(); });
    events_.reserve(events_.capacity() + capacity);  // a burst of pick-ups
}

void Engine::step(std::uint64_t step_index, bool counting) {
    const double t = double(step_index) * dt_;
    if (storage_sort_interval_ > 0 && ++steps_since_sort_ >= storage_sort_interval_) sort_storage();
    events_.clear();
    if (pickup_) pickup_->begin_step(step_index, t, dt_, state_, stats_, events_);
    scheduler_.begin_step(state_, t, dt_, events_);

    auto t0 = Clock::now();
    if (scene_.effects.turbulence) update_turbulence(scene_, state_, dt_, domain_);  // flow
    const auto flow_done = Clock::now();
    times_.forces_integration += std::chrono::duration<double>(flow_done - t0).count();
    // Forces, integrator, and the bed's candidates.
    const double excursion = integrate(t, flow_done);

    scheduler_.resolve(state_, t, dt_, excursion, events_);  // bed rebound and collisions
    if (fluid_)  // the impulse the straight paths after contacts left out
        scheduler_.for_each_chord_cut(
            [&](const ChordCut& c) { fluid_->remove_impulse(c.y, c.du); });

    t0 = Clock::now();
    stats_.on_events(events_, state_, counting);
    if (fluid_) fluid_->on_events(events_, counting);
    end_of_step(counting);  // the bed patches left, boundaries, statistics of the state
    // The grains' impulses into the column; a pick-up feels its new shear at the bed.
    if (fluid_ && fluid_->end_step(counting) && pickup_)
        pickup_->feel_bed_shear(fluid_->fluid_shear_at_bed());
    if (nan_count_ > 0) diverged(t + dt_);
    if (pickup_) pickup_->end_step(t + dt_, state_, stats_);
    times_.statistics += seconds_since(t0);
}

double Engine::integrate(double t, Clock::time_point start) {
    // Chunk by chunk, the integrator and then the search for bed contacts, which reads
    // the chunk's new end states while they are still in cache: as a pass of its own it
    // read them back from memory at N >= 1e5. Returns the largest excursion in x.
    const std::size_t n = state_.size();
    if (pass_seconds_.size() < std::size_t(max_threads()))
        pass_seconds_.resize(std::size_t(max_threads()));
    for (ThreadSeconds& ts : pass_seconds_) ts = ThreadSeconds{};
    // On one thread each chunk starts when the last ended: two clock reads a chunk, as many
    // as the two stages took apart (at 8 particles a step, each read shows).
    const bool serial = n < kParallelMin;
    const bool fused = scheduler_.fusing();
    Clock::time_point serial_clock = start;
    std::atomic<std::size_t> lost{0};
    const auto chunk = [&](std::size_t first, std::size_t last) {
        const auto begin = serial ? serial_clock : Clock::now();
        const std::size_t bad =
            dynamics_.advance_chunk(physics_, dynamics_.rk45, state_, dt_, first, last);
        if (fluid_) fluid_->add_impulses(state_, first, last);  // the fluid's on the grains
        const auto integrated = Clock::now();
        ThreadSeconds& ts = pass_seconds_[std::size_t(thread_id())];
        ts.integrator += std::chrono::duration<double>(integrated - begin).count();
        double worst = 0.0;
        if (bad > 0) {  // diverged: no contacts are sought from such states
            lost += bad;
            if (fused) scheduler_.abandon_fusion();
        } else
            worst = scheduler_.find_bed_candidates(state_, first, last);
        const auto done = Clock::now();
        ts.bed += std::chrono::duration<double>(done - integrated).count();
        if (serial) serial_clock = done;
        return worst;
    };
    // Tile fusion (scheduler.hpp): after each chunk, the contacts of the tiles whose
    // particles have all been moved, while they are in cache.
    const double excursion = max_over_chunks(
        n, 0.0,
        [&](std::size_t first, std::size_t last) {
            const double worst = chunk(first, last);
            if (fused) scheduler_.after_chunk(state_, last, worst);
            return worst;
        },
        fused ? Share::contiguous : Share::balanced);
    double integrator = 0, bed = 0;
    for (const ThreadSeconds& ts : pass_seconds_) integrator += ts.integrator, bed += ts.bed;
    if (!serial) {
        // The pass's wall time (its fused tiles' aside), split between the two stages as
        // their thread times are.
        const double wall =
            std::max(0.0, seconds_since(start) - (fused ? scheduler_.fused_seconds() : 0.0));
        const double bed_share = integrator + bed > 0 ? bed / (integrator + bed) : 0.0;
        integrator = wall * (1.0 - bed_share);
        bed = wall * bed_share;
    }
    times_.forces_integration += integrator;
    scheduler_.add_bed_seconds(bed);
    if (lost > 0) {
        nan_count_ += lost;
        diverged(t + dt_);
    }
    return excursion;
}

void Engine::end_of_step(bool counting) {
    // Three stages, each its own function, over one chunk at a time: at N = 1e6 the
    // arrays are far out of cache, and three passes would read y three times.
    const std::size_t n = state_.size();
    stats_.begin_sample(n, counting);
    std::atomic<std::size_t> bad{0};
    for_chunks(
        n,
        [&](std::size_t first, std::size_t last) {
            scheduler_.leave_patches(state_, first, last);  // bed patches
            bad += apply_boundaries(first, last);           // periodic x
            stats_.sample_chunk(state_, first, last);       // statistics
        },
        Share::balanced);
    nan_count_ += bad.load();
    stats_.end_sample(n, dt_);
}

std::size_t Engine::apply_boundaries(std::size_t first, std::size_t last) {
    // Periodic x; returns the count of non-finite states. Almost no particle
    // crosses an end in a step: a vector pass counts the crossings and the non-finite
    // states, and only a chunk with a crossing is walked again to wrap it.
    double* x = state_.x.data();
    ContactFields* contact = state_.contact.data();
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
        outside += periodic & !((x[i] >= 0.0) & (x[i] < length)) ? 1.0 : 0.0;  // no branch
    }
    if (outside > 0.0)
        for (std::size_t i = first; i < last; ++i)
            if (!(x[i] >= 0.0 && x[i] < length)) {
                const long long crossed = periodic_.wrap(x[i]);
                wraps[i] += crossed;
                contact[i].patch_origin -= double(crossed) * length;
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
    single.effects.fluid_coupling = false;  // a single grain in clear water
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
    if (scene.particles.by_pickup) return eff;  // N follows the pick-ups; L is given
    prerun = run_prerun(scene, control);
    if (!(prerun->mean_u > 0.0) || prerun->samples.empty())
        throw InputError(
            fmt::format("the single-particle pre-run did not saltate (mean velocity {:.3g} m/s "
                        "after {:.3g} s); "
                        "the particle count from MPM needs a moving particle",
                        prerun->mean_u, prerun->simulated));
    const Derived der = derive(scene);
    const double d = scene.sediment.diameter;
    // The flow chart's step 2: N = q_B L / (A3 d^2 u_p), rounded; L adjusted so N is exact.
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

bool Engine::restored() {
    const std::size_t n = state_.size();
    bool sizes = true;
    state_.for_each_carried_array([&](auto& a) { sizes = sizes && (a.size() == n || a.empty()); });
    if (!sizes || state_.contact.size() != n || !scheduler_.restored()) return false;
    std::vector<std::uint8_t> seen(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
        const std::uint64_t id = state_.id(k);
        if (id >= n || seen[id]) return false;
        seen[id] = 1;
        state_.slot_of_id[id] = std::uint32_t(k);
    }
    if (fluid_) fluid_->restored();
    return true;
}

namespace {

// What a checkpoint does not hold, so that the run writes none and cannot be resumed: the
// pick-up source's state, the coupled column's. nullptr when the run can be resumed.
const char* not_resumable(const Engine& engine) {
    if (engine.pickup()) return "a pick-up run (particles.count: pickup)";
    if (engine.fluid()) return "a run with the effect fluid_coupling";
    return nullptr;
}

// The particles' start: a fresh run places them; a resumed one puts the checkpoint's state
// back. Returns the steps done.
std::uint64_t start_state(const Scene& sc, const std::optional<Prerun>& prerun,
                          const RunControl& control, Engine& engine) {
    if (!control.resume) {
        if (engine.pickup()) return 0;  // the slab starts empty
        start_particles(sc, prerun ? &*prerun : nullptr, engine);
        return 0;
    }
    if (const char* why = not_resumable(engine))
        throw InputError(fmt::format("{} cannot be resumed; run it again", why));
    control.resume->restore(engine);
    return control.resume->header().steps;
}

std::string below_threshold_note(const PickupSource& p) {
    return fmt::format(
        "tau* = {:.4g} is at or below the pick-up threshold k2 tau*_c = {:.4g}: no grain is "
        "picked up, so the run holds N = 0 and no statistics",
        p.tau_star(), p.model().threshold());
}

// The file's start: a fresh run begins it with the first frame; a resumed one reopens the
// .part at the checkpoint's rows and reads its hop lists back into the statistics.
void start_output(const Scene& sc, const std::optional<Prerun>& prerun, OutputWriter& writer,
                  const RunControl& control, Engine& engine, std::size_t n,
                  std::optional<double> length) {
    if (!control.resume) {
        writer.set_pickup(engine.pickup());
        writer.begin(sc, n, length, prerun ? &*prerun : nullptr, engine.derived());
        writer.frame(0.0, engine.state());
    } else {
        writer.reopen(sc, n, length, control.resume->header().rows, engine.statistics(),
                      control.resume->held_events());
    }
    if (control.notice && !writer.defaults_notice().empty())
        control.notice(writer.defaults_notice());
}

// After a flush point: the engine's state and the output's held events at this block end,
// handed to the writer thread, which writes the checkpoint with the rows of that flush once
// they are on disk.
void checkpoint_after_flush(CheckpointWriter& checkpoints, const std::string& effective_yaml,
                            std::uint64_t done, Engine& engine, OutputWriter& writer) {
    auto state = std::make_shared<const std::string>(checkpoints.engine_state(engine));
    auto held = std::make_shared<const EventRows>(writer.held_events());
    writer.after_flush([&checkpoints, effective_yaml, done, state, held](const SeriesRows& rows) {
        checkpoints.write(effective_yaml, done, rows, *state, *held);
    });
}

}  // namespace

bool end_statistics_block(Engine& engine, double t) {
    PickupSource* const pickup = engine.pickup();
    if (!pickup) return engine.statistics().end_block();
    const Scene::Run& run = engine.scene().run;
    if (!pickup->counting()) {
        pickup->block_settles(t, run.convergence_tol);
        return false;
    }
    return engine.statistics().end_block(pickup->end_block());
}

RunOutcome simulate(const Scene& scene, OutputWriter* writer, const RunControl& control) {
    const auto wall0 = Clock::now();
    RunOutcome out;
    std::optional<Prerun> prerun;
    auto tp = Clock::now();
    // A resumed run's scene is effective already, and its pre-run is in the .part.
    out.effective = control.resume ? scene : resolve_scene(scene, prerun, control);
    const double prerun_seconds = seconds_since(tp);
    const Scene& sc = out.effective;
    out.prerun = prerun;
    const bool by_pickup = sc.particles.by_pickup;
    out.n = by_pickup ? 0 : std::size_t(*sc.particles.count);
    out.length = sc.mode == Mode::group ? sc.domain.length : std::nullopt;

    Engine engine(sc, StreamDomain::particle,
                  by_pickup ? std::size_t(sc.particles.max_count) : out.n, out.length.value_or(0.0),
                  control.all_pairs_broad_phase);
    if (by_pickup) engine.start_pickup(bed_shear_stress(sc));
    PickupSource* const pickup = engine.pickup();
    const ParticleArrays& s = engine.state();
    const std::string effective_yaml = control.checkpoints ? emit_scene(sc) : std::string();
    const StepPlan plan(sc, sc.run.t_end);
    std::uint64_t done = 0;
    auto finish = [&](bool complete) {
        if (pickup) {
            out.n = std::size_t(pickup->ids_issued());
            out.mean_n = pickup->total().duration > 0 ? pickup->total().mean_n()
                         : pickup->picks_up()         ? std::nan("")
                                                      : 0.0;
        }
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
        if (engine.fluid()) out.fluid = engine.fluid()->profile();
        if (writer) {
            const auto t0 = Clock::now();
            writer->finish(out, engine.statistics());
            out.times.output += seconds_since(t0);
        }
        if (complete && control.checkpoints) control.checkpoints->remove();
    };
    // Outside the try: a scene whose particles cannot be placed fails before any output.
    done = out.resumed_at = start_state(sc, prerun, control, engine);
    try {
        if (writer) start_output(sc, prerun, *writer, control, engine, out.n, out.length);
        // Below the pick-up threshold nothing ever moves: the run is complete at once.
        const bool idle = pickup && !pickup->picks_up();
        if (idle) out.note = below_threshold_note(*pickup);
        while (!idle && done < plan.total) {
            check_interrupt(control);
            engine.step(done, pickup ? pickup->counting() : done >= plan.spin_up);
            ++done;
            const double t = double(done) * sc.numerics.dt;
            if (writer) {
                const auto t0 = Clock::now();
                writer->events(engine.step_events());
                if (done % std::uint64_t(sc.run.output_stride) == 0) writer->frame(t, s);
                engine.times().output += seconds_since(t0);
            }
            if (plan.block_ends(done)) {
                if (engine.fluid()) engine.fluid()->end_block();
                const bool converged = end_statistics_block(engine, t);
                bool flushed = false;
                if (writer) {
                    const auto t0 = Clock::now();
                    flushed = writer->block(engine.statistics(), done);
                    engine.times().output += seconds_since(t0);
                }
                if (converged) {
                    out.converged = true;
                    break;
                }
                // After each flush the .part holds every row up to here: the checkpoint
                // says where to go on from.
                if (flushed && control.checkpoints && !not_resumable(engine)) {
                    const auto t0 = Clock::now();
                    checkpoint_after_flush(*control.checkpoints, effective_yaml, done, engine,
                                           *writer);
                    engine.times().checkpoint += seconds_since(t0);
                }
            }
            if (control.progress && done % 500 == 0)
                control.progress(double(done) / double(plan.total));
        }
    } catch (const Interrupted&) {
        finish(false);  // status: interrupted
        throw;
    } catch (const PartUnreadable&) {
        throw;  // the resume starts the run again (app/cmd_run.cpp); the .part is not ours
    } catch (const std::exception& e) {
        if (writer) writer->set_failure(e.what());
        finish(false);
        throw;
    }
    finish(true);
    return out;
}

}  // namespace bedload

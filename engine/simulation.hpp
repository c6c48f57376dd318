// The run, following the paper's flow chart (fig. 5):
//   1. single-particle pre-run -> 2. particle count from MPM -> 3. initial states
//   4. advance with contacts   -> 5. relaunch stopped particles -> 6. block statistics
// Each step: flow + forces + integrator, then bed rebound and collisions (the
// contact scheduler), then boundaries, then statistics.
#pragma once
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/physics.hpp"
#include "engine/fluid_coupling.hpp"
#include "engine/integrator.hpp"
#include "engine/pickup.hpp"
#include "engine/scheduler.hpp"
#include "engine/statistics.hpp"
#include "engine/storage_order.hpp"

namespace bedload {

struct StageTimes {
    double prerun = 0, forces_integration = 0, bed_contacts = 0, pair_contacts = 0;
    double statistics = 0, output = 0, checkpoint = 0, wall = 0;
    // Of output: waiting for the writer thread; and that thread's own time.
    double output_wait = 0, writer = 0;
};

// The pre-run's distilled result (the flow chart's steps 1-3).
struct Prerun {
    double mean_u = 0;  // [m/s]
    Summary summary;
    std::vector<double> pdf_stderr, u_over_ustar_stderr;
    std::vector<InitialState> samples;  // states (y, u, v) drawn along the pre-run
    double simulated = 0;
    bool converged = false;
};

// One particle system advancing in time: the inner loop shared by the pre-run and the run.
class Engine {
  public:
    Engine(const Scene& scene, StreamDomain domain, std::size_t n, double length,
           bool all_pairs_broad_phase = false);

    ParticleArrays& state() { return state_; }
    const ParticleArrays& state() const { return state_; }
    Statistics& statistics() { return stats_; }
    const ContactScheduler& contacts() const { return scheduler_; }
    ContactScheduler& scheduler() { return scheduler_; }
    const PeriodicX& periodic() const { return periodic_; }
    const Physics& physics() const { return physics_; }
    const Dynamics& dynamics() const { return dynamics_; }
    const Derived& derived() const { return derived_; }
    const Scene& scene() const { return scene_; }
    // This step's events; their i and j are the particles' numbers (ParticleArrays::id).
    const std::vector<Event>& step_events() const { return events_; }
    StageTimes& times() { return times_; }
    std::uint64_t nan_count() const { return nan_count_; }
    // The coupled fluid column (effect fluid_coupling), else nullptr.
    const FluidCoupling* fluid() const { return fluid_.get(); }
    FluidCoupling* fluid() { return fluid_.get(); }
    // `particles.count: pickup`: from now on the grains come from the bed at the pick-up
    // rate of `bed_shear_stress` [Pa] and leave when they stop; the engine, built for
    // particles.max_count, starts empty. nullptr in other runs.
    void start_pickup(double bed_shear_stress);
    PickupSource* pickup() { return pickup_ ? &*pickup_ : nullptr; }
    const PickupSource* pickup() const { return pickup_ ? &*pickup_ : nullptr; }

    // Advances one step from t = step * dt; statistics count when `counting`.
    void step(std::uint64_t step_index, bool counting);
    double dt() const { return dt_; }

    // Steps between two sorts of the storage into x order (storage_order.hpp); 0: never.
    // By default kStorageSortInterval for N >= kStorageSortMin with pair collisions (the
    // broad phase's order is what the storage is sorted into), else 0. Particle i of
    // state() is then the particle numbered state().id(i).
    void set_storage_sort_interval(std::uint32_t steps);
    std::uint32_t storage_sort_interval() const { return storage_sort_interval_; }
    std::uint64_t storage_sorts() const { return storage_sorts_; }

    // Everything a later step reads, for f(member): every carried per-particle array in
    // storage order, the storage sort's phase, the scheduler's and the statistics' state;
    // what a checkpoint saves (checkpoint.hpp). After a restore, restored() rebuilds what
    // follows from it and says whether it fits this engine's N and effects.
    template <class F>
    void visit_checkpoint(F&& f) {
        state_.for_each_carried_array(f);
        f(steps_since_sort_), f(storage_sorts_), f(nan_count_);
        scheduler_.visit_checkpoint(f);
        stats_.visit_checkpoint(f);
        if (fluid_) fluid_->visit_checkpoint(f);
    }
    bool restored();

  private:
    // Moves every per-particle array into the broad phase's x order.
    void sort_storage();
    // The integrator's pass, with the bed candidates of each chunk; throws if it diverged.
    double integrate(double t, std::chrono::steady_clock::time_point start);
    // The end-of-step pass: each chunk of particles once, while it is in cache.
    void end_of_step(bool counting);
    std::size_t apply_boundaries(std::size_t first, std::size_t last);
    [[noreturn]] void diverged(double t) const;

    const Scene& scene_;
    std::unique_ptr<FluidCoupling> fluid_;  // before physics_, which points into it
    Physics physics_;
    Derived derived_;
    PeriodicX periodic_;
    Dynamics dynamics_;
    ContactScheduler scheduler_;
    Statistics stats_;
    ParticleArrays state_;
    std::vector<Event> events_;
    StageTimes times_;
    StreamDomain domain_;
    double dt_;
    std::uint64_t nan_count_ = 0;
    struct alignas(64) ThreadSeconds {  // a thread's time in integrate()'s two stages
        double integrator = 0, bed = 0;
    };
    std::vector<ThreadSeconds> pass_seconds_;
    std::uint32_t storage_sort_interval_ = 0, steps_since_sort_ = 0;
    std::uint64_t storage_sorts_ = 0;
    std::optional<PickupSource> pickup_;
};

class OutputWriter;

struct RunOutcome {
    Scene effective;
    bool converged = false;
    bool complete = false;
    std::uint64_t steps = 0;
    double simulated = 0;
    std::uint64_t resumed_at = 0;  // the step a resumed run went on from (0: a fresh run)
    std::size_t n = 1;
    std::optional<double> length;
    ContactCounters counters;
    std::uint64_t nan_count = 0;
    StageTimes times;
    std::optional<Prerun> prerun;
    std::optional<FluidProfile> fluid;  // with the effect fluid_coupling
    std::string note;  // one line for the user (a run below the pick-up threshold), or ""
    std::optional<double> mean_n;  // pick-up runs: the counted mean N (NaN: none counted)
};

class Checkpoint;
class CheckpointWriter;

struct RunControl {
    const std::atomic<bool>* interrupt = nullptr;   // set by a signal handler
    std::function<void(double fraction)> progress;  // for the progress bar
    bool all_pairs_broad_phase = false;             // the test oracle
    // Writes a checkpoint after each flush of the run file (engine/checkpoint.hpp).
    CheckpointWriter* checkpoints = nullptr;
    // Goes on from this checkpoint: the scene is its effective scene, and the writer's
    // .part is reopened at its rows.
    const Checkpoint* resume = nullptr;
    // Told when the run starts what its outputs keep otherwise than the scene says literally.
    std::function<void(const std::string&)> notice;
};

// The flow chart's steps 1-2: the pre-run and the particle count. Fills in N and L.
Prerun run_prerun(const Scene& scene, const RunControl& control = {});
// Resolves `auto` values (N, L) into an effective scene; runs the pre-run when needed.
Scene resolve_scene(const Scene& scene, std::optional<Prerun>& prerun,
                    const RunControl& control = {});

// The flow chart's step 3, the starting states as `run` makes them: the scene's explicit
// particles.initial (checked for overlaps when particles collide), else one particle
// resting on the bed at x = 0 (single mode), else the group spread over L with states
// drawn from the pre-run's samples by `seed` (place_group). Input errors throw InputError.
std::vector<InitialState> place_group(const Scene& scene, const Prerun& prerun, std::uint64_t seed);
void start_particles(const Scene& scene, const Prerun* prerun, Engine& engine);

// A statistics block of `engine` ends at t: closes it and says whether the run has
// converged. A pick-up run counts from the block at which N has settled, and its
// convergence test includes N.
bool end_statistics_block(Engine& engine, double t);

// The whole run; writes to `writer` when given. Throws on failure.
RunOutcome simulate(const Scene& scene, OutputWriter* writer, const RunControl& control = {});

}  // namespace bedload

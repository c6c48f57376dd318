// The effect fluid_coupling in the engine (docs/fluid-coupling.md): the grains take
// streamwise momentum from the flow and the flow slows down. Each step the integrator's
// streamwise impulse on each moving grain, m (u_end - u) (every fluid force term as the
// equation of motion applies it; the model has no streamwise body force), is binned at the
// grain's height at the start of the step. Every fluid.update_steps steps the bins, per unit
// time and bed area (L d: the slab is one grain thick), update the column
// (core/fluid_column.hpp), which the grains' forces look up from then on.
//
// The sums are exact: each impulse is a whole number of quanta (m u* 2^-36) summed as
// integers, so that neither the thread count nor the storage order changes a bit.
//
// The physical balance: in steady state the grains' streamwise gain from the fluid equals
// their streamwise loss at the bed (impacts and stops, less the momentum of pick-ups),
// which the step's events carry. Both are summed per block for the report's check.
#pragma once
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/fluid_column.hpp"
#include "core/physics.hpp"
#include "core/scene.hpp"
#include "engine/events.hpp"
#include "engine/state.hpp"

namespace bedload {

// What the run file stores in /fluid (engine/run_file_fluid.cpp).
struct FluidBlock {
    double duration = 0;                                  // counted simulated time [s]
    std::vector<double> velocity, tau_fluid, tau_grains;  // time means at the bin centres
    double bed_shear = 0;                                 // time mean of tau_f(0) [Pa]
    double grain_gain = 0;      // the grains' streamwise gain from the fluid [Pa]
    double bed_loss = 0;        // their streamwise loss at the bed [Pa]
    std::uint64_t clipped = 0;  // bins clipped at the updates of the block
    // The column at the block's end: U at the bin edges and tau_f per bin (the closure).
    std::vector<double> end_edge_velocity, end_tau_fluid;

    template <class F>
    void visit(F&& f) {
        f(duration), f(velocity), f(tau_fluid), f(tau_grains), f(bed_shear), f(grain_gain);
        f(bed_loss), f(clipped), f(end_edge_velocity), f(end_tau_fluid);
    }
};

struct FluidProfile {
    std::vector<double> y_over_d, edge_y_over_d;  // bin centres, and edges (bins + 1)
    std::vector<double> velocity, log_law, tau_fluid, tau_grains;  // time means [m/s, Pa]
    FluidBlock total;                                              // the run's sums
    std::vector<FluidBlock> blocks;
    std::uint64_t clipped = 0;  // bins clipped over the whole run (spin-up included)
    std::uint64_t updates = 0;  // updates of the column
    double total_stress = 0;    // rho u*^2 [Pa]
    double bin_width_d = 0, relaxation_s = 0, averaging = 0;
    int update_steps = 0;
};

// The shortest fluid.relaxation_s at which the explicit exchange of loop gain K with an
// update interval Dt_u does not overshoot: the averaged map's factor a - (1 - a) K, a =
// exp(-Dt_u / T), stays above -1 for T > Dt_u / ln((K + 1) / (K - 1)); for K <= 1 any
// T >= Dt_u.
double stable_relaxation(double gain, double interval);

class FluidCoupling {
  public:
    FluidCoupling(const Scene& scene, const Physics& clear_water, double length);

    // The column's view for the grains' forces (Physics::column).
    const ColumnFlow& flow() const { return column_->flow(); }
    const FluidColumn& column() const { return *column_; }
    // tau_f(0) [Pa]: the fluid shear at the bed (FluidColumn::fluid_shear_at_bed).
    double fluid_shear_at_bed() const { return column_->fluid_shear_at_bed(); }

    // After the integrator's pass over the particles [first, last), on the calling thread:
    // their impulses, binned at their start heights.
    void add_impulses(const ParticleArrays& s, std::size_t first, std::size_t last);
    // The part of a grain's impulse that a contact left unapplied (the straight path after
    // it): du per unit mass, at start height y.
    void remove_impulse(double y, double du) {
        const double quanta = std::nearbyint(mass_ * du * inv_quantum_);
        thread_bins_[std::size_t(column_->flow().bin(y))] -= std::int64_t(quanta);
    }
    // The bed's streamwise exchange in this step's events (after the contacts).
    void on_events(const std::vector<Event>& events, bool counting);
    // The step's end: the threads' bins summed; every update_steps steps the column
    // updated; the column felt this step sampled when counting. Returns whether the
    // column was updated.
    bool end_step(bool counting);
    // The statistics' block ends: its sums become a block.
    void end_block();
    FluidProfile profile() const;

    // The loop gain K of the exchange with the grains in `s` at the clear-water column (the
    // start): how much more stress the grains take per unit of stress the column gives
    // up, sum_i (m / (L d)) (|U(y_i) - u_i| / w_s) / tau_p U(y_i) / (2 rho u*^2), with
    // tau_p the drag relaxation time at the slip w_s (docs/fluid-coupling.md, stability).
    double start_gain(const ParticleArrays& s, double settling_speed, double relaxation_time) const;
    // Dt_u = update_steps dt [s].
    double update_interval() const { return double(update_steps_) * dt_; }

    template <class F>
    void visit_checkpoint(F&& f) {
        column_->visit_checkpoint(f);
        f(pending_), f(steps_pending_), f(block_), f(total_), f(blocks_), f(clipped_);
        f(updates_);
    }
    void restored() { column_->restored(); }

  private:
    void sample(FluidBlock& b) const;
    void start_block(FluidBlock& b) const;

    LogLawFlow clear_water_;
    double d_, dt_, per_area_, quantum_, inv_quantum_, mass_;
    int update_steps_;
    double relaxation_s_, averaging_;
    std::unique_ptr<FluidColumn> column_;
    // Per thread, kRowsPerThread rows of this step's quanta per bin (add_impulses).
    static constexpr std::size_t kRowsPerThread = 4;
    std::size_t bins_, stride_;
    std::vector<std::int64_t> thread_bins_;
    std::vector<double> pending_;  // impulse per bin since the last update [N s]
    std::uint32_t steps_pending_ = 0;
    FluidBlock block_, total_;
    std::vector<FluidBlock> blocks_;
    std::uint64_t clipped_ = 0, updates_ = 0;
};

}  // namespace bedload

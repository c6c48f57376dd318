#include "engine/fluid_coupling.hpp"

#include <cmath>

#include "core/simd_math.hpp"
#include "engine/parallel.hpp"

namespace bedload {

namespace {

// The sums of a block (or the run) as time means.
FluidBlock as_means(const FluidBlock& sums) {
    FluidBlock m = sums;
    const double t = sums.duration > 0 ? sums.duration : 1.0;
    for (auto* v : {&m.velocity, &m.tau_fluid, &m.tau_grains})
        for (double& x : *v) x /= t;
    m.bed_shear /= t;
    m.grain_gain /= t;
    m.bed_loss /= t;
    return m;
}

}  // namespace

double stable_relaxation(double gain, double interval) {
    if (!(gain > 1.0)) return interval;
    return std::max(interval, interval / std::log((gain + 1.0) / (gain - 1.0)));
}

double FluidCoupling::start_gain(const ParticleArrays& s, double settling_speed,
                                 double relaxation_time) const {
    const double per_grain =
        mass_ / per_area_ / (settling_speed * relaxation_time * 2.0 * column_->total_stress());
    double gain = 0.0;  // in the order of the slots: the same sum on any thread count
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.resting[i]) continue;
        const double u = clear_water_.velocity(s.y[i]);
        gain += std::abs(u - s.u[i]) * u;
    }
    return gain * per_grain;
}

FluidCoupling::FluidCoupling(const Scene& scene, const Physics& p, double length)
    : clear_water_(p.flow),
      d_(p.d),
      dt_(scene.numerics.dt),
      per_area_(length * p.d),
      mass_(p.mass),
      update_steps_(scene.fluid.update_steps),
      relaxation_s_(scene.fluid.relaxation_s) {
    // A grain's impulse in one step is a small fraction of m u*: 2^-36 of it resolves it
    // to about 1e-9, and 1e6 grains of m u* each stay far inside an int64 sum.
    quantum_ = p.mass * p.flow.u_star * std::ldexp(1.0, -36);
    inv_quantum_ = 1.0 / quantum_;
    averaging_ = std::exp(-double(update_steps_) * dt_ / relaxation_s_);
    column_ = std::make_unique<FluidColumn>(p, scene.fluid.bin_width_d * p.d,
                                            scene.stats.max_height_d * p.d, averaging_);
    bins_ = column_->bins();
    stride_ = (bins_ + 7) / 8 * 8;  // a row on cache lines of its own
    thread_bins_.assign(std::size_t(max_threads()) * kRowsPerThread * stride_, 0);
    pending_.assign(bins_, 0.0);
    start_block(block_);
    start_block(total_);
}

void FluidCoupling::start_block(FluidBlock& b) const {
    b = FluidBlock{};
    b.velocity.assign(bins_, 0.0);
    b.tau_fluid.assign(bins_, 0.0);
    b.tau_grains.assign(bins_, 0.0);
}

// Tile by tile: each grain's bin and quanta first, in a loop without branches or stores
// to the bins (the compiler's vector loop), then the sums, which go to the thread's rows
// in turn, so that consecutive grains in one bin do not each wait for the last one's store.
void FluidCoupling::add_impulses(const ParticleArrays& s, std::size_t first, std::size_t last) {
    const auto t = std::size_t(thread_id());
    const std::size_t row_values = kRowsPerThread * stride_;
    if (thread_bins_.size() < (t + 1) * row_values) return;  // (never: sized for every thread)
    std::int64_t* rows = &thread_bins_[t * row_values];
    const ColumnFlow f = column_->flow();  // a copy: the vector loop keeps it in registers
    const double mass = mass_, inv_quantum = inv_quantum_;
    const std::size_t stride = stride_;
    constexpr std::size_t kTile = 256;
    alignas(64) std::int32_t bin[kTile];
    alignas(64) double quanta[kTile];
    for (std::size_t o = first; o < last; o += kTile) {
        const std::size_t m = std::min(kTile, last - o);
        const double* __restrict u = &s.u[o];
        const double* __restrict u_end = &s.u_end[o];
        const double* __restrict y = &s.y[o];
        const std::uint8_t* __restrict resting = &s.resting[o];
#pragma omp simd simdlen(kSimdLanes)
        for (std::size_t k = 0; k < m; ++k) {
            const double moving = 1.0 - double(resting[k]);  // 1 or 0: a resting grain takes none
            quanta[k] = moving * std::nearbyint(mass * (u_end[k] - u[k]) * inv_quantum);
            bin[k] = f.bin(y[k]);
        }
        constexpr std::size_t R = kRowsPerThread;
        std::int64_t* row[R];
        for (std::size_t r = 0; r < R; ++r) row[r] = rows + r * stride;
        std::size_t k = 0;
        for (; k + R <= m; k += R)
            for (std::size_t r = 0; r < R; ++r) row[r][bin[k + r]] += std::int64_t(quanta[k + r]);
        for (; k < m; ++k) row[k % R][bin[k]] += std::int64_t(quanta[k]);
    }
}

void FluidCoupling::on_events(const std::vector<Event>& events, bool counting) {
    if (!counting) return;
    // Streamwise momentum the bed takes: an impact's u_in - u_out, a stop's u_in (the
    // rebound velocity it loses), less a pick-up's u_out.
    double loss = 0.0;
    for (const Event& ev : events) switch (ev.kind) {
            case EventKind::bed_impact:
                loss += ev.u_in - ev.u_out;
                break;
            case EventKind::stop:
                loss += ev.u_in;
                break;
            case EventKind::relaunch:
                loss -= ev.u_out;
                break;
            case EventKind::particle_collision:
                break;
        }
    block_.bed_loss += mass_ * loss / per_area_;
}

bool FluidCoupling::end_step(bool counting) {
    double step_impulse = 0.0;
    const std::size_t rows = thread_bins_.size() / stride_;
    for (std::size_t k = 0; k < bins_; ++k) {
        std::int64_t quanta = 0;  // integers: the sum is the same in any order
        for (std::size_t r = 0; r < rows; ++r) {
            quanta += thread_bins_[r * stride_ + k];
            thread_bins_[r * stride_ + k] = 0;
        }
        const double impulse = double(quanta) * quantum_;
        pending_[k] += impulse;
        step_impulse += impulse;
    }
    if (counting) {
        block_.grain_gain += step_impulse / per_area_;
        sample(block_);
    }
    if (++steps_pending_ < std::uint32_t(update_steps_)) return false;
    // The stress each bin's grains took over the interval, per unit time and bed area.
    const double per = 1.0 / (per_area_ * double(update_steps_) * dt_);
    std::vector<double>& taken = pending_;
    for (double& x : taken) x *= per;
    const std::size_t clipped = column_->update(taken);
    clipped_ += clipped;
    if (counting) block_.clipped += clipped;
    ++updates_;
    std::fill(pending_.begin(), pending_.end(), 0.0);
    steps_pending_ = 0;
    return true;
}

void FluidCoupling::sample(FluidBlock& b) const {
    const FluidColumn& c = *column_;
    for (std::size_t k = 0; k < bins_; ++k) {
        b.velocity[k] += c.flow().velocity(c.centre(k)) * dt_;
        b.tau_fluid[k] += c.fluid_stress()[k] * dt_;
        b.tau_grains[k] += c.grain_stress()[k] * dt_;
    }
    b.bed_shear += c.fluid_shear_at_bed() * dt_;
    b.duration += dt_;
}

void FluidCoupling::end_block() {
    FluidBlock done = as_means(block_);
    done.end_edge_velocity = column_->edge_velocities();
    done.end_tau_fluid = column_->fluid_stress();
    blocks_.push_back(std::move(done));
    total_.duration += block_.duration;
    for (std::size_t k = 0; k < bins_; ++k) {
        total_.velocity[k] += block_.velocity[k];
        total_.tau_fluid[k] += block_.tau_fluid[k];
        total_.tau_grains[k] += block_.tau_grains[k];
    }
    total_.bed_shear += block_.bed_shear;
    total_.grain_gain += block_.grain_gain;
    total_.bed_loss += block_.bed_loss;
    total_.clipped += block_.clipped;
    start_block(block_);
}

FluidProfile FluidCoupling::profile() const {
    const FluidColumn& c = *column_;
    FluidProfile out;
    for (std::size_t k = 0; k < bins_; ++k) {
        out.y_over_d.push_back(c.centre(k) / d_);
        out.edge_y_over_d.push_back(c.edge(k) / d_);
        out.log_law.push_back(clear_water_.velocity(c.centre(k)));
    }
    out.edge_y_over_d.push_back(c.edge(bins_) / d_);
    out.total = as_means(total_);
    out.velocity = out.total.velocity;
    out.tau_fluid = out.total.tau_fluid;
    out.tau_grains = out.total.tau_grains;
    out.blocks = blocks_;
    out.clipped = clipped_;
    out.updates = updates_;
    out.total_stress = c.total_stress();
    out.bin_width_d = c.bin_width() / d_;
    out.relaxation_s = relaxation_s_;
    out.averaging = averaging_;
    out.update_steps = update_steps_;
    return out;
}

}  // namespace bedload

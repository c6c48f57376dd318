// The steps of `run` (simulate) on an engine a test can read: its statistics blocks end
// where simulate ends them (end_statistics_block), without the run file.
#pragma once
#include <cmath>
#include <cstdint>

#include "engine/simulation.hpp"

namespace bedload::test {

inline void step_as_run(Engine& e, const Scene& eff) {
    const double dt = eff.numerics.dt;
    const auto steps = std::uint64_t(std::llround(eff.run.t_end / dt));
    const auto spin = std::uint64_t(std::llround(eff.run.spin_up / dt));
    const auto block = std::uint64_t(std::llround(eff.run.block / dt));
    for (std::uint64_t k = 0; k < steps; ++k) {
        const PickupSource* p = e.pickup();
        e.step(k, p ? p->counting() : k >= spin);
        const std::uint64_t done = k + 1;
        if (done > spin && (done - spin) % block == 0) {
            if (e.fluid()) e.fluid()->end_block();
            end_statistics_block(e, double(done) * dt);
        }
    }
}

}  // namespace bedload::test

// Small scenes shared by the tests.
#pragma once
#include <utility>
#include <vector>

#include "core/scene.hpp"

namespace bedload::test {

// Particles in still water with no forces: straight lines between contacts.
inline Scene free_flight(CollisionTiming timing, std::vector<InitialState> init,
                         double length = 0.1) {
    Scene s;
    s.mode = Mode::group;
    s.flow.u_star = 0.0;
    s.effects = Effects{};
    s.effects.drag = s.effects.added_mass = s.effects.gravity = false;
    s.effects.bed_rebound = s.effects.stopping = false;
    s.effects.particle_collisions = s.effects.periodic_x = true;
    s.numerics.collision_timing = timing;
    s.domain.length = length;
    s.particles.initial = std::move(init);
    s.particles.count = int(s.particles.initial.size());
    s.run.t_end = 1.0;
    s.run.spin_up = 0.0;
    return s;
}

}  // namespace bedload::test
